#include "gps_nmea_bridge/serial_line.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

namespace gps_nmea {
namespace {

bool speed_of(int baud, speed_t* speed) {
  switch (baud) {
    case 4800: *speed = B4800; return true;
    case 9600: *speed = B9600; return true;
    case 19200: *speed = B19200; return true;
    case 38400: *speed = B38400; return true;
    case 57600: *speed = B57600; return true;
    case 115200: *speed = B115200; return true;
    case 230400: *speed = B230400; return true;
    case 460800: *speed = B460800; return true;
    case 921600: *speed = B921600; return true;
    default: return false;
  }
}

}  // namespace

bool SerialLine::open(const std::string& path, int baud, std::string* error) {
  close();
  speed_t speed;
  if (!speed_of(baud, &speed)) {
    *error = "unsupported baud rate " + std::to_string(baud);
    return false;
  }
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISCHR(st.st_mode)) {
    *error = path + " is not a character device";
    return false;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  termios tio;
  if (::tcgetattr(fd, &tio) != 0) {
    *error = path + ": not a terminal: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | CRTSCTS | PARENB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    *error = path + ": cannot configure: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

void SerialLine::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

long SerialLine::read(char* buffer, std::size_t size, int timeout_ms, std::string* error) {
  if (fd_ < 0) {
    *error = "not open";
    return -1;
  }
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return 0;
    *error = std::string("poll: ") + std::strerror(errno);
    return -1;
  }
  if (ready == 0) return 0;
  if (p.revents & (POLLERR | POLLNVAL)) {
    *error = "device error";
    return -1;
  }
  const ssize_t n = ::read(fd_, buffer, size);
  if (n > 0) return n;
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  // Readable but 0 bytes, a hang-up or an I/O error: the device went away.
  *error = n == 0 ? "hang-up" : std::string("read: ") + std::strerror(errno);
  return -1;
}

}  // namespace gps_nmea
