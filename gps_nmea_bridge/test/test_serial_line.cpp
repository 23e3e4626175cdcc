// SerialLine on a pseudo-terminal: reads bytes, reports a hang-up as a loss, refuses
// paths that are not character devices.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <pty.h>
#include <string>
#include <unistd.h>

#include "gps_nmea_bridge/serial_line.h"

using gps_nmea::SerialLine;

namespace {

struct Pty {
  int master = -1, slave = -1;
  std::string path;
  Pty() {
    char name[128];
    if (::openpty(&master, &slave, name, nullptr, nullptr) == 0) path = name;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};

TEST(SerialLine, ReadsWhatTheDeviceSends) {
  Pty pty;
  ASSERT_FALSE(pty.path.empty());
  SerialLine line;
  std::string error;
  ASSERT_TRUE(line.open(pty.path, 9600, &error)) << error;
  const std::string sentence = "$GPGGA,085032.00,,,,,0,00,,,M,,M,,*50\r\n";
  ASSERT_EQ(::write(pty.master, sentence.data(), sentence.size()),
            static_cast<ssize_t>(sentence.size()));
  std::string got;
  char buf[256];
  for (int i = 0; i < 20 && got.size() < sentence.size(); ++i) {
    const long n = line.read(buf, sizeof buf, 100, &error);
    ASSERT_GE(n, 0) << error;
    got.append(buf, static_cast<std::size_t>(n));
  }
  EXPECT_EQ(got, sentence);
  EXPECT_EQ(line.read(buf, sizeof buf, 10, &error), 0);  // nothing more: a timeout, not a loss
}

TEST(SerialLine, HangUpIsReportedAsLoss) {
  Pty pty;
  ASSERT_FALSE(pty.path.empty());
  SerialLine line;
  std::string error;
  ASSERT_TRUE(line.open(pty.path, 115200, &error)) << error;
  ::close(pty.slave);
  pty.slave = -1;
  ::close(pty.master);  // the "cable" is pulled
  pty.master = -1;
  char buf[64];
  long n = 0;
  for (int i = 0; i < 10 && n == 0; ++i) n = line.read(buf, sizeof buf, 50, &error);
  EXPECT_EQ(n, -1);
  EXPECT_FALSE(error.empty());
}

TEST(SerialLine, RefusesWhatIsNotACharacterDevice) {
  char path[] = "/tmp/gps_serial_line_testXXXXXX";
  const int fd = ::mkstemp(path);
  ASSERT_GE(fd, 0);
  ::close(fd);
  SerialLine line;
  std::string error;
  EXPECT_FALSE(line.open(path, 9600, &error));
  EXPECT_NE(error.find("not a character device"), std::string::npos) << error;
  ::unlink(path);
  EXPECT_FALSE(line.open("/nonexistent/tty", 9600, &error));
  EXPECT_FALSE(line.open("/dev/null", 12345, &error));  // not a standard baud rate
}

}  // namespace
