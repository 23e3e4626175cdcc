// A pseudo-terminal that looks like the board's serial port: the master side is ours,
// the slave device gets a stable symlink (e.g. /tmp/imu_board_virtual) that the driver
// opens. We keep the slave open too, so the master never sees EIO/hang-up when the
// driver closes and reopens the port. Closing removes the symlink (the cable pulled);
// opening again makes a new pty behind the same path (plugged back in).
#pragma once

#include <cstddef>
#include <string>
#include <sys/types.h>

namespace imu_board {
namespace sim {

class PtyLink {
 public:
  PtyLink() = default;
  ~PtyLink() { close(); }
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;

  // Refuses to replace an existing path that is not a symlink.
  bool open(const std::string& symlink_path, std::string& error);
  void close();
  bool isOpen() const { return master_ >= 0; }
  int masterFd() const { return master_; }
  const std::string& slavePath() const { return slave_path_; }

  // Non-blocking; bytes written / read, 0 when it would block, -1 on error (errno).
  ssize_t writeSome(const char* data, size_t n);
  ssize_t readSome(char* data, size_t n);
  // Bytes written but not yet read by the driver (the slave's input queue).
  size_t unread() const;

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace sim
}  // namespace imu_board
