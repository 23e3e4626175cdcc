// A small POSIX termios serial port: raw 8N1, non-blocking reads with a timeout (poll),
// errors as strings (no exceptions). Works with a real tty and with a pseudo-terminal.
// Reconnect and back-off are the caller's business (the driver node).
//
// Threads: one thread reads, and opens and closes the port (the driver's reader); any
// thread may write, ask isOpen()/path() or read the last error. An internal mutex guards
// the descriptor, the path and the error text; write() holds it for the whole write, so a
// close() waits for a write in progress and a write never reaches a closed descriptor.
// read() does not hold it while waiting. Every failing call also returns its own error
// through `error`, so concurrent callers never read each other's message.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <mutex>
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
  bool open(const std::string& path, int baud, std::string* error = nullptr);
  void close();
  bool isOpen() const;
  int fd() const;
  std::string path() const;

  // Waits up to timeout_ms for data and reads at most cap bytes. Returns the number
  // read (> 0), 0 on timeout, -1 on error or hang-up (the port should be reopened;
  // *error / lastError() says why).
  ssize_t read(char* buf, size_t cap, int timeout_ms, std::string* error = nullptr);
  // Writes all bytes (waiting up to timeout_ms in total). False + *error if not.
  bool write(const char* data, size_t len, int timeout_ms = 1000, std::string* error = nullptr);

  // The error of the last failing call from any thread (a copy).
  std::string lastError() const;

  static bool isSupportedBaud(int baud);

 private:
  // Records what (under the lock held by the caller) and returns false / -1.
  bool fail(const std::string& what, std::string* error);
  void closeLocked();

  mutable std::mutex mutex_;  // guards fd_, path_, error_
  int fd_ = -1;
  std::string path_;
  std::string error_;
};

}  // namespace imu_board
