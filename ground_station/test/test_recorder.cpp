// The recorder against a stand-in for rosbag (a shell script that behaves like
// `rosbag record -O file`: writes file.active, renames it to file on SIGINT).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <fstream>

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
