// The virtual board on a real pseudo-terminal: the symlink appears, frames arrive in
// real time, commands are answered, a disconnect fault removes the device and a new one
// appears at the same path. Tolerances are generous: the machine is shared.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fcntl.h>
#include <string>
#include <sys/stat.h>
#include <termios.h>
#include <thread>
#include <unistd.h>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/sim/board_runner.h"
#include "imu_board_driver/sim/simulated_board.h"

using namespace imu_board;
using namespace imu_board::sim;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int openPort(const std::string& path, double timeout_s) {
  double end = now_s() + timeout_s;
  while (now_s() < end) {
    int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd >= 0) {
      termios t;
      if (tcgetattr(fd, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(fd, TCSANOW, &t);
      }
      return fd;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

// Reads for duration_s, decoding; returns the D frames. A read error (hang-up) ends early.
std::vector<DataFields> readFor(int fd, double duration_s, FrameDecoder& dec, bool* hung_up = nullptr) {
  std::vector<DataFields> out;
  std::vector<Frame> frames;
  char buf[4096];
  double end = now_s() + duration_s;
  while (now_s() < end) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      frames.clear();
      dec.feed(buf, static_cast<size_t>(n), frames);
      for (const Frame& f : frames) {
        if (f.code != 'D') continue;
        DataFields d;
        dec.parseData(f, d);
        out.push_back(d);
      }
    } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      if (hung_up) *hung_up = true;
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  return out;
}

std::string tempPort(const char* tag) {
  return "/tmp/imu_board_test_" + std::string(tag) + "_" + std::to_string(::getpid());
}

}  // namespace

TEST(BoardRunner, StreamsInRealTimeAndAnswersCommands) {
  SimulatedBoardConfig cfg;
  SimulatedBoard board(cfg);
  RunnerConfig rc;
  rc.port = tempPort("rt");
  BoardRunner runner(board, rc);
  std::atomic<bool> stop{false};
  std::string error;
  bool ok = false;
  std::thread th([&] {
    RunnerHooks h;
    h.should_stop = [&] { return stop.load(); };
    ok = runner.run(h, error);
  });
  int fd = openPort(rc.port, 3.0);
  ASSERT_GE(fd, 0) << "no pty at " << rc.port;
  struct stat st;
  ASSERT_EQ(::lstat(rc.port.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  FrameDecoder dec;
  readFor(fd, 0.2, dec);  // whatever was queued before we opened
  double t0 = now_s();
  std::vector<DataFields> d = readFor(fd, 1.0, dec);
  double elapsed = now_s() - t0;
  EXPECT_NEAR(static_cast<double>(d.size()), 400.0 * elapsed, 40.0);
  ASSERT_GT(d.size(), 10u);
  // ts advances like the wall clock
  double span_s = (d.back().get(FieldId::ts) - d.front().get(FieldId::ts)) * 1e-6;
  EXPECT_NEAR(span_s, elapsed, 0.1);
  ASSERT_EQ(::write(fd, "$CPS0*\r\n", 8), 8);
  readFor(fd, 0.2, dec);
  std::vector<DataFields> after_stop = readFor(fd, 0.3, dec);
  EXPECT_EQ(after_stop.size(), 0u);
  ASSERT_EQ(::write(fd, "$CPR1*\r\n", 8), 8);
  std::vector<DataFields> polled = readFor(fd, 0.3, dec);
  ASSERT_EQ(polled.size(), 1u);
  EXPECT_TRUE(polled[0].has(FieldId::mx) && polled[0].has(FieldId::p));
  EXPECT_EQ(dec.counters().frames_dropped, 0u);
  ::close(fd);
  stop = true;
  th.join();
  EXPECT_TRUE(ok) << error;
  EXPECT_NE(::access(rc.port.c_str(), F_OK), 0) << "symlink left behind";
  EXPECT_GT(runner.lineCounters().data_frames_sent, 400u);
}

TEST(BoardRunner, DisconnectRemovesTheDeviceAndBringsANewOne) {
  SimulatedBoardConfig cfg;
  std::string e;
  ASSERT_TRUE(cfg.line.faults.parse("disconnect@1.0:0.6", e));
  SimulatedBoard board(cfg);
  RunnerConfig rc;
  rc.port = tempPort("dc");
  BoardRunner runner(board, rc);
  std::atomic<bool> stop{false};
  std::string error;
  std::thread th([&] {
    RunnerHooks h;
    h.should_stop = [&] { return stop.load(); };
    runner.run(h, error);
  });
  int fd = openPort(rc.port, 3.0);
  ASSERT_GE(fd, 0);
  char first_target[256] = {};
  ASSERT_GT(::readlink(rc.port.c_str(), first_target, sizeof first_target - 1), 0);
  FrameDecoder dec;
  bool hung_up = false;
  readFor(fd, 3.0, dec, &hung_up);
  EXPECT_TRUE(hung_up) << "the pty did not go away";
  ::close(fd);
  // gone for a while, then back at the same path
  bool seen_missing = ::access(rc.port.c_str(), F_OK) != 0;
  int fd2 = openPort(rc.port, 3.0);
  ASSERT_GE(fd2, 0) << "the device did not come back";
  EXPECT_TRUE(seen_missing);
  FrameDecoder dec2;
  std::vector<DataFields> d = readFor(fd2, 0.5, dec2);
  EXPECT_GT(d.size(), 100u);  // data resumes
  ::close(fd2);
  stop = true;
  th.join();
  EXPECT_EQ(runner.disconnects(), 1u);
  EXPECT_GT(board.counters().dropped_by_fault, 150u);  // ~0.6 s of frames were lost with the line
}
