// SerialPort on a pseudo-terminal pair, and refusing paths that are not serial ports.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "imu_board_driver/serial_port.h"

using imu_board::SerialPort;

TEST(SerialPort, RoundTripOverPty) {
  int master = -1, slave = -1;
  char name[256];
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  close(slave);  // the port opens it by name
  SerialPort port;
  ASSERT_TRUE(port.open(name, 115200)) << port.lastError();
  EXPECT_TRUE(port.isOpen());

  char buf[64];
  EXPECT_EQ(port.read(buf, sizeof(buf), 20), 0);  // nothing yet: timeout

  const std::string to_host = "$PCDts:1,n:2,*\r\n";
  ASSERT_EQ(write(master, to_host.data(), to_host.size()), static_cast<ssize_t>(to_host.size()));
  std::string got;
  for (int i = 0; i < 50 && got.size() < to_host.size(); ++i) {
    const ssize_t n = port.read(buf, sizeof(buf), 100);
    ASSERT_GE(n, 0) << port.lastError();
    got.append(buf, static_cast<size_t>(n));
  }
  EXPECT_EQ(got, to_host);  // raw: CR LF not translated

  const std::string to_board = "$CPS1*\r\n";
  ASSERT_TRUE(port.write(to_board.data(), to_board.size())) << port.lastError();
  std::string echoed;
  for (int i = 0; i < 50 && echoed.size() < to_board.size(); ++i) {
    const ssize_t n = read(master, buf, sizeof(buf));
    if (n > 0) echoed.append(buf, static_cast<size_t>(n));
    else usleep(10000);
  }
  EXPECT_EQ(echoed, to_board);

  // The other end going away is reported as an error, not a timeout forever.
  close(master);
  bool failed = false;
  for (int i = 0; i < 10 && !failed; ++i) failed = port.read(buf, sizeof(buf), 100) < 0;
  EXPECT_TRUE(failed);
  EXPECT_FALSE(port.lastError().empty());
  port.close();
  EXPECT_FALSE(port.isOpen());
}

TEST(SerialPort, RefusesRegularFileDirectoryMissingPathAndBadBaud) {
  char path[] = "/tmp/test_serial_port_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  SerialPort port;
  EXPECT_FALSE(port.open(path, 115200));
  EXPECT_NE(port.lastError().find("not a character device"), std::string::npos) << port.lastError();
  unlink(path);
  EXPECT_FALSE(port.open("/tmp", 115200));
  EXPECT_NE(port.lastError().find("not a character device"), std::string::npos);
  EXPECT_FALSE(port.open("/dev/does_not_exist_tty", 115200));
  EXPECT_NE(port.lastError().find("/dev/does_not_exist_tty"), std::string::npos);
  EXPECT_FALSE(port.open("/dev/null", 115200));  // a character device, but not a tty
  EXPECT_NE(port.lastError().find("tty"), std::string::npos) << port.lastError();
  EXPECT_FALSE(port.open("/dev/null", 12345));
  EXPECT_NE(port.lastError().find("baud"), std::string::npos);
  EXPECT_FALSE(port.isOpen());
  char buf[4];
  EXPECT_EQ(port.read(buf, sizeof(buf), 0), -1);
  EXPECT_FALSE(port.write("x", 1));
  EXPECT_TRUE(SerialPort::isSupportedBaud(115200));
  EXPECT_FALSE(SerialPort::isSupportedBaud(115201));
}
