// SerialPort on a pseudo-terminal pair, and refusing paths that are not serial ports.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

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

// The driver's pattern: one reader thread opens, reads and reopens the port; service
// threads write commands meanwhile; the cable is pulled (the pty's master closed, the
// path gone) and put back (a new pty behind the same path) twice. Every call returns its
// own verdict; nothing crashes, and under ThreadSanitizer (make test-tsan) nothing races.
TEST(SerialPort, CommandsWhileTheCableIsPulledAndPutBack) {
  const std::string path = "/tmp/test_serial_port_cable_" + std::to_string(getpid());
  std::mutex master_mutex;  // the board side's descriptor: used, closed and replaced
  int master = -1;
  auto plug = [&] {
    std::lock_guard<std::mutex> lock(master_mutex);
    int m = -1, s = -1;
    char name[256];
    ASSERT_EQ(openpty(&m, &s, name, nullptr, nullptr), 0);
    close(s);
    fcntl(m, F_SETFL, O_NONBLOCK);  // the board thread must never block holding the lock
    unlink(path.c_str());
    ASSERT_EQ(symlink(name, path.c_str()), 0);
    master = m;
  };
  auto unplug = [&] {
    std::lock_guard<std::mutex> lock(master_mutex);
    unlink(path.c_str());
    close(master);
    master = -1;
  };
  plug();

  SerialPort port;
  std::atomic<bool> stop{false};
  std::atomic<int> opens{0}, losses{0}, bytes{0};
  std::thread reader([&] {
    char buf[256];
    while (!stop) {
      if (!port.isOpen()) {
        std::string error;
        if (port.open(path, 115200, &error)) ++opens;
        else std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      std::string error;
      const ssize_t n = port.read(buf, sizeof(buf), 20, &error);
      if (n < 0) {
        EXPECT_FALSE(error.empty());
        ++losses;
        port.close();
      } else {
        bytes += static_cast<int>(n);
      }
    }
  });
  std::atomic<int> sent{0}, refused{0};
  std::vector<std::thread> writers;
  for (int w = 0; w < 2; ++w) {
    writers.emplace_back([&] {
      const std::string command = "$CPS1*\r\n";
      while (!stop) {
        std::string error;
        if (port.write(command.data(), command.size(), 50, &error)) {
          ++sent;
        } else {
          EXPECT_FALSE(error.empty());
          ++refused;
        }
        (void)port.isOpen();
        (void)port.path();
        (void)port.lastError();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
  }
  // The board side: drains commands and sends a few bytes back while plugged.
  std::thread board([&] {
    char buf[256];
    while (!stop) {
      {
        std::lock_guard<std::mutex> lock(master_mutex);
        if (master >= 0) {
          (void)!::write(master, "$PCL*\r\n", 7);
          (void)!::read(master, buf, sizeof(buf));
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  for (int cycle = 0; cycle < 2; ++cycle) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    unplug();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    plug();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  reader.join();
  for (auto& t : writers) t.join();
  board.join();
  unplug();
  EXPECT_GE(opens.load(), 3);   // first plug and both replugs
  EXPECT_GE(losses.load(), 2);  // both pulls seen as errors, not as silence
  EXPECT_GT(sent.load(), 0);
  EXPECT_GT(refused.load(), 0);  // while unplugged
  EXPECT_GT(bytes.load(), 0);
}
