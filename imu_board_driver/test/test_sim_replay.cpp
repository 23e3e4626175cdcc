// Replay of a recording as board frames: the conversion to counts is the inverse of the
// driver's default calibration, frames follow the recording's timing, and on the real
// SparkFun Razor bag the decoded frames equal the bag within half a count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/sim/bag_recording.h"
#include "imu_board_driver/sim/replay_board.h"

using namespace imu_board;
using namespace imu_board::sim;

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env && *env ? env : IMU_STACK_DATA_DIR;
}

RecordedSample sample(double t, double a, double w, bool mag, double b) {
  RecordedSample s{};
  s.stamp_s = t;
  s.accel_mps2[0] = a; s.accel_mps2[1] = -a; s.accel_mps2[2] = 9.81;
  s.gyro_radps[0] = w; s.gyro_radps[1] = 0.5 * w; s.gyro_radps[2] = -w;
  s.has_mag = mag;
  s.mag_tesla[0] = b; s.mag_tesla[1] = -b; s.mag_tesla[2] = 2 * b;
  return s;
}

struct Decoded {
  std::vector<DataFields> data;
  std::vector<Frame> frames;
  DecoderCounters counters;
};

Decoded runAndDecode(ReplayBoard& board, double t_end, double step,
                     const std::vector<std::pair<double, std::string>>& commands = {}) {
  OutputQueue q;
  std::string bytes;
  size_t next = 0;
  const long steps = std::lround(t_end / step);
  for (long i = 0; i <= steps; ++i) {
    double t = i * step;
    while (next < commands.size() && commands[next].first <= t + 1e-9) {
      board.receive(commands[next].second.data(), commands[next].second.size());
      ++next;
    }
    board.runUntil(t, q);
    bytes.append(q.data(), q.size());
    q.consume(q.size());
  }
  Decoded d;
  FrameDecoder dec;
  dec.feed(bytes.data(), bytes.size(), d.frames);
  dec.finish(d.frames);
  for (const Frame& f : d.frames) {
    if (f.code != 'D') continue;
    DataFields x;
    dec.parseData(f, x);
    d.data.push_back(x);
  }
  d.counters = dec.counters();
  return d;
}

}  // namespace

TEST(Replay, ConversionIsTheInverseOfTheDefaultScales) {
  std::vector<RecordedSample> in;
  for (int i = 0; i < 200; ++i) in.push_back(sample(10.0 + 0.0145 * i, 0.37 * i - 30, 0.211 * i - 20, i % 3 == 0, 1e-7 * i - 5e-5));
  std::vector<ReplayCounts> out;
  size_t bad = 0;
  ReplayScales sc;
  ASSERT_TRUE(convertRecording(in, sc, out, bad));
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_NEAR(out[i].t_s, in[i].stamp_s - 10.0, 1e-9);
    EXPECT_LE(std::fabs(out[i].ax * sc.accel_mps2_per_count - in[i].accel_mps2[0]), 0.5 * sc.accel_mps2_per_count + 1e-12);
    EXPECT_LE(std::fabs(out[i].gy * sc.gyro_radps_per_count - in[i].gyro_radps[1]), 0.5 * sc.gyro_radps_per_count + 1e-12);
    EXPECT_EQ(out[i].has_mag, in[i].has_mag);
    if (in[i].has_mag) {
      EXPECT_LE(std::fabs(out[i].mz * sc.mag_tesla_per_count - in[i].mag_tesla[2]), 0.5 * sc.mag_tesla_per_count + 1e-15);
    }
  }
  // 40 rad/s (beyond the ITG-3200's 2000 deg/s) is not clipped: the text protocol has no limit
  in[5].gyro_radps[0] = 40.0;
  ASSERT_TRUE(convertRecording(in, sc, out, bad));
  EXPECT_EQ(out[5].gx, std::llround(40.0 / sc.gyro_radps_per_count));
  in[7].accel_mps2[2] = std::nan("");
  EXPECT_FALSE(convertRecording(in, sc, out, bad));
  EXPECT_EQ(bad, 7u);
  in[7].accel_mps2[2] = 1.0;
  in[9].stamp_s = in[8].stamp_s - 0.1;  // back in time
  EXPECT_FALSE(convertRecording(in, sc, out, bad));
  EXPECT_EQ(bad, 9u);
}

TEST(Replay, FramesFollowTheRecordingsTiming) {
  std::vector<RecordedSample> in;
  for (int i = 0; i < 100; ++i) in.push_back(sample(3.0 + 0.01 * i + (i % 2) * 0.0013, 1.0, 0.1, i % 2 == 0, 3e-5));
  std::vector<ReplayCounts> counts;
  size_t bad;
  ASSERT_TRUE(convertRecording(in, ReplayScales(), counts, bad));
  ReplayConfig rc;
  ReplayBoard board(rc, counts);
  Decoded d = runAndDecode(board, 2.0, 0.01, {{1.2, "$CPG10*\r\n"}});
  EXPECT_EQ(d.counters.frames_dropped, 0u);
  ASSERT_EQ(d.data.size(), 100u);
  EXPECT_TRUE(board.finished());
  for (size_t i = 0; i < d.data.size(); ++i) {
    double ts_expected = 1e6 + std::floor((0.5 + counts[i].t_s) * 1e6 + 0.5);
    EXPECT_NEAR(d.data[i].get(FieldId::ts), ts_expected, 1.0);
    EXPECT_EQ(d.data[i].has(FieldId::mx), counts[i].has_mag);
    EXPECT_EQ(d.data[i].get(FieldId::n), i + 1);
  }
  int errors = 0;
  for (const Frame& f : d.frames) errors += f.code == 'E';
  EXPECT_EQ(errors, 1);  // gather is not available in replay
}

TEST(Replay, WaitsForS1AndLoops) {
  std::vector<RecordedSample> in;
  for (int i = 0; i < 50; ++i) in.push_back(sample(0.02 * i, 1.0, 0.1, true, 3e-5));
  std::vector<ReplayCounts> counts;
  size_t bad;
  ASSERT_TRUE(convertRecording(in, ReplayScales(), counts, bad));
  ReplayConfig rc;
  rc.line.stream_on_start = false;
  rc.loop = true;
  ReplayBoard board(rc, counts);
  Decoded d = runAndDecode(board, 5.0, 0.01, {{1.0, "$CPS1*\r\n"}});
  // starts 0.5 s after S1 (taken at the batch before it, 0.99 s), 1 s per loop: 3.51 s of samples
  EXPECT_NEAR(static_cast<double>(d.data.size()), 3.51 * 50, 3);
  for (size_t i = 1; i < d.data.size(); ++i)
    ASSERT_NEAR(d.data[i].get(FieldId::ts) - d.data[i - 1].get(FieldId::ts), 20000.0, 1.0);
  EXPECT_FALSE(board.finished());
}

TEST(Replay, SparkfunRazorBagRoundTripsWithinHalfACount) {
  const std::string bag = dataDir() + "/bags/sparkfun_razor.bag";
  if (!std::ifstream(bag).good()) GTEST_SKIP() << "real data not found: " << bag << " (set IMU_STACK_DATA_DIR)";
  std::vector<RecordedSample> rec;
  std::string error;
  ASSERT_TRUE(readBagRecording(bag, "/imu/data_raw", "/imu/mag", rec, error)) << error;
  ASSERT_EQ(rec.size(), 2144u);
  std::vector<ReplayCounts> counts;
  size_t bad;
  ReplayScales sc;
  ASSERT_TRUE(convertRecording(rec, sc, counts, bad));
  ReplayBoard board(ReplayConfig(), counts);
  Decoded d = runAndDecode(board, counts.back().t_s + 1.0, 0.05);
  ASSERT_TRUE(board.finished());
  ASSERT_EQ(d.data.size(), rec.size());
  EXPECT_EQ(d.counters.frames_dropped, 0u);
  double worst_a = 0, worst_w = 0, worst_b = 0;
  int with_mag = 0;
  for (size_t i = 0; i < rec.size(); ++i) {
    const DataFields& f = d.data[i];
    const FieldId a[3] = {FieldId::ax, FieldId::ay, FieldId::az}, w[3] = {FieldId::gx, FieldId::gy, FieldId::gz},
                  m[3] = {FieldId::mx, FieldId::my, FieldId::mz};
    for (int k = 0; k < 3; ++k) {
      worst_a = std::max(worst_a, std::fabs(f.get(a[k]) * sc.accel_mps2_per_count - rec[i].accel_mps2[k]));
      worst_w = std::max(worst_w, std::fabs(f.get(w[k]) * sc.gyro_radps_per_count - rec[i].gyro_radps[k]));
      if (rec[i].has_mag) worst_b = std::max(worst_b, std::fabs(f.get(m[k]) * sc.mag_tesla_per_count - rec[i].mag_tesla[k]));
    }
    with_mag += f.has(FieldId::mx);
    if (i > 0) {
      double dts = f.get(FieldId::ts) - d.data[i - 1].get(FieldId::ts);
      ASSERT_NEAR(dts, (rec[i].stamp_s - rec[i - 1].stamp_s) * 1e6, 1.0) << i;
    }
  }
  EXPECT_EQ(with_mag, 2144);
  EXPECT_LE(worst_a, 0.5 * sc.accel_mps2_per_count + 1e-9);
  EXPECT_LE(worst_w, 0.5 * sc.gyro_radps_per_count + 1e-9);
  EXPECT_LE(worst_b, 0.5 * sc.mag_tesla_per_count + 1e-15);
}
