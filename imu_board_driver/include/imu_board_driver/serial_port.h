// A small POSIX termios serial port: raw 8N1, non-blocking reads with a timeout (poll),
// errors as strings (no exceptions). Works with a real tty and with a pseudo-terminal.
// Reconnect and back-off are the caller's business (the driver node).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>

namespace imu_board {

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens path (must be a character device; a symlink to one is fine) raw 8N1 at baud,
  // one of 1200 2400 4800 9600 19200 38400 57600 115200 230400 460800 500000 576000
  // 921600 1000000 2000000. Closes a port already open first. False + lastError().
  bool open(const std::string& path, int baud);
  void close();
  bool isOpen() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

  // Waits up to timeout_ms for data and reads at most cap bytes. Returns the number
  // read (> 0), 0 on timeout, -1 on error or hang-up (the port should be reopened;
  // lastError() says why).
  ssize_t read(char* buf, size_t cap, int timeout_ms);
  // Writes all bytes (waiting up to timeout_ms in total). False + lastError() if not.
  bool write(const char* data, size_t len, int timeout_ms = 1000);

  const std::string& lastError() const { return error_; }

  static bool isSupportedBaud(int baud);

 private:
  bool fail(const std::string& what);
  int fd_ = -1;
  std::string path_;
  std::string error_;
};

}  // namespace imu_board
