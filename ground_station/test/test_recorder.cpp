// The recorder against a stand-in for rosbag (a shell script that behaves like
// `rosbag record -O file`: writes file.active, renames it to file on SIGINT).
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ground_station/recorder.h"

using namespace ground_station;

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/gs_recorder_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    fake_ = dir_ + "/fake_rosbag";
    std::ofstream f(fake_);
    // $1 = record, $2 = -O, $3 = file, then topics (written into the file)
    f << "#!/bin/sh\n"
         "out=\"$3\"; shift 3\n"
         "trap 'mv \"$out.active\" \"$out\"; exit 0' INT\n"
         "echo \"$@\" > \"$out.active\"\n"
         "while true; do sleep 0.05; done\n";
    f.close();
    chmod(fake_.c_str(), 0755);
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  // A stand-in that grows its bag by 4 kB every 50 ms until SIGINT.
  std::string growingFake() {
    const std::string path = dir_ + "/growing_rosbag";
    std::ofstream f(path);
    f << "#!/bin/sh\n"
         "out=\"$3\"\n"
         "trap 'mv \"$out.active\" \"$out\"; exit 0' INT\n"
         ": > \"$out.active\"\n"
         "while true; do head -c 4096 /dev/zero >> \"$out.active\"; sleep 0.05; done\n";
    f.close();
    chmod(path.c_str(), 0755);
    return path;
  }
  // Waits until checkLimits() says stop (or 10 s); returns its reason.
  static std::string waitForLimit(const Recorder& r) {
    std::string why;
    for (int i = 0; i < 500 && r.checkLimits(&why); ++i) usleep(20000);
    return why;
  }
  std::string dir_, fake_;
};

TEST_F(RecorderTest, StartStopClosesTheBag) {
  Recorder r(fake_);
  std::string file, error, message;
  ASSERT_TRUE(r.start(dir_ + "/bags/deeper", {"/imu/data_raw", "/imu/mag"}, 1765760000, &file, &error)) << error;
  EXPECT_EQ(file, dir_ + "/bags/deeper/ground_station_2025-12-15-00-53-20.bag");
  EXPECT_TRUE(r.running());
  std::string why;
  for (int i = 0; i < 100 && access((file + ".active").c_str(), F_OK) != 0; ++i) usleep(20000);
  EXPECT_TRUE(r.poll(&why));
  // a second start while recording is refused
  std::string f2;
  EXPECT_FALSE(r.start(dir_, {"/x"}, 1765760000, &f2, &error));
  EXPECT_TRUE(r.stop(&message)) << message;
  EXPECT_FALSE(r.running());
  std::ifstream in(file);
  std::string topics;
  std::getline(in, topics);
  EXPECT_EQ(topics, "/imu/data_raw /imu/mag");
  EXPECT_FALSE(r.stop(&message));  // not recording
  // same second again: a new name, the first bag is kept
  ASSERT_TRUE(r.start(dir_ + "/bags/deeper", {"/a"}, 1765760000, &f2, &error));
  EXPECT_NE(f2, file);
  for (int i = 0; i < 100 && access((f2 + ".active").c_str(), F_OK) != 0; ++i) usleep(20000);
  EXPECT_TRUE(r.stop(&message)) << message;
}

TEST_F(RecorderTest, RefusesNoTopicsAndNoticesAnEarlyExit) {
  Recorder r(fake_);
  std::string file, error, why;
  EXPECT_FALSE(r.start(dir_, {}, 0, &file, &error));
  EXPECT_FALSE(r.running());
  Recorder missing(dir_ + "/no_such_program");
  ASSERT_TRUE(missing.start(dir_, {"/a"}, 0, &file, &error));  // exec fails in the child
  for (int i = 0; i < 100 && missing.poll(&why); ++i) usleep(20000);
  EXPECT_FALSE(missing.running());
  EXPECT_EQ(why, "recorder exited with status 127");
  EXPECT_FALSE(r.start("/proc/no_such_dir", {"/a"}, 0, &file, &error));
}

TEST(RecorderNames, HomeExpansion) {
  setenv("HOME", "/home/pilot", 1);
  EXPECT_EQ(expandHome("~/.ros/ground_station"), "/home/pilot/.ros/ground_station");
  EXPECT_EQ(expandHome("~"), "/home/pilot");
  EXPECT_EQ(expandHome("/abs/~x"), "/abs/~x");
  EXPECT_EQ(recordFileName("/d/", 0), "/d/ground_station_1970-01-01-00-00-00.bag");
}

TEST_F(RecorderTest, ABagThatReachesItsSizeOrDurationIsToldToStop) {
  Recorder r(growingFake());
  RecordLimits size_only;
  size_only.max_size_mb = 0.02;  // 20 kB: five writes of the stand-in
  size_only.max_duration_s = 0;
  size_only.min_free_mb = 0;
  r.setLimits(size_only);
  std::string file, error, message;
  ASSERT_TRUE(r.start(dir_, {"/a"}, 0, &file, &error)) << error;
  std::string why = waitForLimit(r);
  EXPECT_NE(why.find("record_max_size_mb"), std::string::npos) << why;
  EXPECT_GE(r.bagBytes(), 20000);
  EXPECT_TRUE(r.stop(&message)) << message;

  RecordLimits duration_only = size_only;
  duration_only.max_size_mb = 0;
  duration_only.max_duration_s = 0.5;
  r.setLimits(duration_only);
  ASSERT_TRUE(r.start(dir_, {"/a"}, 1, &file, &error)) << error;
  std::string early;
  EXPECT_TRUE(r.checkLimits(&early)) << early;  // not yet
  why = waitForLimit(r);
  EXPECT_NE(why.find("record_max_duration_s"), std::string::npos) << why;
  EXPECT_TRUE(r.stop(&message)) << message;
}

TEST_F(RecorderTest, TheFreeSpaceFloorRefusesAStartAndStopsARecording) {
  const long long free_bytes = freeBytes(dir_);
  ASSERT_GT(free_bytes, 0);
  Recorder r(fake_);
  RecordLimits floor;
  floor.min_free_mb = 2.0 * static_cast<double>(free_bytes) / 1e6;  // more than the disk has
  r.setLimits(floor);
  std::string file, error, message;
  EXPECT_FALSE(r.start(dir_, {"/a"}, 0, &file, &error));
  EXPECT_NE(error.find("record_min_free_mb"), std::string::npos) << error;
  EXPECT_FALSE(r.running());
  // started above the floor, the disk then "fills": the next check says stop
  floor.min_free_mb = 1;
  r.setLimits(floor);
  ASSERT_TRUE(r.start(dir_, {"/a"}, 0, &file, &error)) << error;
  std::string why;
  EXPECT_TRUE(r.checkLimits(&why)) << why;
  floor.min_free_mb = 2.0 * static_cast<double>(free_bytes) / 1e6;
  r.setLimits(floor);
  EXPECT_FALSE(r.checkLimits(&why));
  EXPECT_NE(why.find("left free"), std::string::npos) << why;
  r.stop(&message);
}

TEST_F(RecorderTest, TheChildInheritsNoSocket) {
  // a listening socket without close-on-exec, at a descriptor number no shell uses
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  ASSERT_EQ(::dup2(s, 77), 77);
  ::close(s);
  const std::string fds = dir_ + "/fds_rosbag";
  {
    std::ofstream f(fds);
    f << "#!/bin/sh\n"
         "out=\"$3\"\n"
         "trap 'mv \"$out.active\" \"$out\"; exit 0' INT\n"
         "ls /proc/$$/fd > \"$out.active\"\n"
         "while true; do sleep 0.05; done\n";
  }
  chmod(fds.c_str(), 0755);
  Recorder r(fds);
  r.setLimits(RecordLimits{0, 0, 0});
  std::string file, error, message;
  ASSERT_TRUE(r.start(dir_, {"/a"}, 0, &file, &error)) << error;
  for (int i = 0; i < 100 && access((file + ".active").c_str(), F_OK) != 0; ++i) usleep(20000);
  usleep(100000);
  EXPECT_TRUE(r.stop(&message)) << message;
  ::close(77);
  std::ifstream in(file);
  std::stringstream listed;
  listed << in.rdbuf();
  std::istringstream words(listed.str());
  std::vector<int> open_fds;
  for (int fd; words >> fd;) open_fds.push_back(fd);
  ASSERT_FALSE(open_fds.empty()) << listed.str();
  for (int fd : open_fds) EXPECT_NE(fd, 77) << "the server's socket lives on in the recorder: " << listed.str();
}
