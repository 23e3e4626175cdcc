// A GPS on its own serial port: raw termios, non-blocking reads with a timeout, and the
// checks of a device path (only character devices are opened). ROS-free.
#pragma once

#include <cstddef>
#include <string>

namespace gps_nmea {

class SerialLine {
 public:
  SerialLine() = default;
  ~SerialLine() { close(); }
  SerialLine(const SerialLine&) = delete;
  SerialLine& operator=(const SerialLine&) = delete;

  // Opens `path` raw (8N1, no flow control) at `baud`; false with *error set when the
  // path is not a character device, the baud rate is not a standard one, or open fails.
  bool open(const std::string& path, int baud, std::string* error);
  void close();
  bool is_open() const { return fd_ >= 0; }

  // Waits up to timeout_ms for bytes. Returns the number read (0 on timeout), or -1
  // when the line is lost (device gone, hang-up, I/O error): close() and reopen then.
  long read(char* buffer, std::size_t size, int timeout_ms, std::string* error);

 private:
  int fd_ = -1;
};

}  // namespace gps_nmea
