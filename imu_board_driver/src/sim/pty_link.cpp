#include "imu_board_driver/sim/pty_link.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

namespace imu_board {
namespace sim {

bool PtyLink::open(const std::string& path, std::string& error) {
  close();
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0 && !S_ISLNK(st.st_mode)) {
    error = path + " exists and is not a symlink; refusing to replace it";
    return false;
  }
  int m = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (m < 0 || ::grantpt(m) != 0 || ::unlockpt(m) != 0) {
    error = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
    if (m >= 0) ::close(m);
    return false;
  }
  char name[128];
  if (::ptsname_r(m, name, sizeof name) != 0) {
    error = std::string("ptsname: ") + std::strerror(errno);
    ::close(m);
    return false;
  }
  int s = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (s < 0) {
    error = std::string("cannot open ") + name + ": " + std::strerror(errno);
    ::close(m);
    return false;
  }
  // Raw line: no echo of the driver's commands, no CR/LF translation, 8 bit.
  struct termios tio;
  if (::tcgetattr(s, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, B115200);
    ::cfsetospeed(&tio, B115200);
    ::tcsetattr(s, TCSANOW, &tio);
  }
  // Symlink atomically: make it under a temporary name, then rename over the path.
  std::string tmp = path + ".tmp" + std::to_string(::getpid());
  ::unlink(tmp.c_str());
  if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    error = "cannot create symlink " + path + " -> " + name + ": " + std::strerror(errno);
    ::unlink(tmp.c_str());
    ::close(s);
    ::close(m);
    return false;
  }
  master_ = m;
  slave_ = s;
  slave_path_ = name;
  link_path_ = path;
  return true;
}

void PtyLink::close() {
  if (!link_path_.empty()) {
    // remove the symlink only if it still points at our pty
    char target[256];
    ssize_t n = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    if (n > 0) {
      target[n] = '\0';
      if (slave_path_ == target) ::unlink(link_path_.c_str());
    }
    link_path_.clear();
  }
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
  slave_ = master_ = -1;
  slave_path_.clear();
}

ssize_t PtyLink::writeSome(const char* data, size_t n) {
  if (master_ < 0) return -1;
  ssize_t r = ::write(master_, data, n);
  if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return 0;
  return r;
}

size_t PtyLink::unread() const {
  int n = 0;
  if (slave_ < 0 || ::ioctl(slave_, FIONREAD, &n) != 0 || n < 0) return 0;
  return static_cast<size_t>(n);
}

ssize_t PtyLink::readSome(char* data, size_t n) {
  if (master_ < 0) return -1;
  ssize_t r = ::read(master_, data, n);
  if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR || errno == EIO)) return 0;
  return r;
}

}  // namespace sim
}  // namespace imu_board
