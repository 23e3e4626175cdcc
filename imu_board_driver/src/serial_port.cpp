// POSIX termios serial port (see serial_port.h).
#include "imu_board_driver/serial_port.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

namespace imu_board {
namespace {

struct BaudEntry {
  int baud;
  speed_t speed;
};
const BaudEntry kBauds[] = {
    {1200, B1200},       {2400, B2400},       {4800, B4800},     {9600, B9600},
    {19200, B19200},     {38400, B38400},     {57600, B57600},   {115200, B115200},
    {230400, B230400},   {460800, B460800},   {500000, B500000}, {576000, B576000},
    {921600, B921600},   {1000000, B1000000}, {2000000, B2000000},
};

bool speedOf(int baud, speed_t& speed) {
  for (const BaudEntry& e : kBauds) {
    if (e.baud == baud) {
      speed = e.speed;
      return true;
    }
  }
  return false;
}

std::string errnoText(int e) { return std::strerror(e); }

}  // namespace

SerialPort::~SerialPort() { close(); }

bool SerialPort::isOpen() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fd_ >= 0;
}

int SerialPort::fd() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fd_;
}

std::string SerialPort::path() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return path_;
}

std::string SerialPort::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

bool SerialPort::isSupportedBaud(int baud) {
  speed_t s;
  return speedOf(baud, s);
}

bool SerialPort::fail(const std::string& what, std::string* error) {
  error_ = what;
  if (error) *error = what;
  return false;
}

bool SerialPort::open(const std::string& path, int baud, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  closeLocked();
  auto fail = [&](const std::string& what) { return SerialPort::fail(what, error); };
  speed_t speed;
  if (!speedOf(baud, speed)) {
    return fail("unsupported baud rate " + std::to_string(baud) +
                " (use 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, ...)");
  }
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    return fail("cannot open serial port " + path + ": " + errnoText(errno));
  }
  if (!S_ISCHR(st.st_mode)) {
    return fail("refusing to open " + path + ": not a character device (a serial port is one)");
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail("cannot open serial port " + path + ": " + errnoText(errno));
  // Check again on the descriptor: the path might have changed since stat().
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) {
    ::close(fd);
    return fail("refusing to open " + path + ": not a character device");
  }
  struct termios tio;
  if (::tcgetattr(fd, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return fail("cannot configure " + path + " (is it a tty?): " + errnoText(e));
  }
  ::cfmakeraw(&tio);  // raw: no echo, no line editing, no CR/LF translation, 8 bits
  tio.c_cflag &= ~(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;  // 8N1, ignore modem lines
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return fail("cannot set " + path + " to " + std::to_string(baud) + " 8N1 raw: " + errnoText(e));
  }
  // No tcflush(): bytes queued before the open are decoded like any others (the decoder
  // resynchronises at the next '$', and late samples sit above the stamp mapper's lower
  // envelope), so a virtual board's first frames are not lost.
  fd_ = fd;
  path_ = path;
  error_.clear();
  return true;
}

void SerialPort::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  closeLocked();
}

void SerialPort::closeLocked() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

ssize_t SerialPort::read(char* buf, size_t cap, int timeout_ms, std::string* error) {
  int fd;
  std::string path;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fd = fd_;
    path = path_;
    if (fd < 0) {
      fail("serial port is not open", error);
      return -1;
    }
  }
  // Waiting and reading happen without the lock: only this thread closes the port.
  auto failed = [&](const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    fail(what, error);
    return ssize_t{-1};
  };
  if (cap == 0) return 0;
  struct pollfd p{fd, POLLIN, 0};
  int r;
  do {
    r = ::poll(&p, 1, timeout_ms);
  } while (r < 0 && errno == EINTR);
  if (r < 0) return failed("poll on " + path + " failed: " + errnoText(errno));
  if (r == 0) return 0;
  if (p.revents & POLLNVAL) return failed("serial port " + path + " descriptor is invalid");
  // Read what is there even when hang-up is also reported (last bytes before unplug).
  ssize_t n;
  do {
    n = ::read(fd, buf, cap);
  } while (n < 0 && errno == EINTR);
  if (n > 0) return n;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && !(p.revents & (POLLHUP | POLLERR))) {
    return 0;
  }
  if (n < 0) return failed("read from " + path + " failed: " + errnoText(errno));
  return failed("serial port " + path + " hung up (device gone or other end closed)");
}

bool SerialPort::write(const char* data, size_t len, int timeout_ms, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto fail = [&](const std::string& what) { return SerialPort::fail(what, error); };
  if (fd_ < 0) return fail("serial port is not open");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  size_t done = 0;
  while (done < len) {
    const ssize_t n = ::write(fd_, data + done, len - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return fail("write to " + path_ + " failed: " + errnoText(errno));
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      return fail("write to " + path_ + " timed out after " + std::to_string(done) + " of " +
                  std::to_string(len) + " bytes");
    }
    struct pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0 && errno != EINTR) return fail("poll on " + path_ + " failed: " + errnoText(errno));
    if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) {
      return fail("serial port " + path_ + " hung up while writing");
    }
  }
  return true;
}

}  // namespace imu_board
