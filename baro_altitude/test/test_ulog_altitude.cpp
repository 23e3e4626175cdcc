// ULog reader and the comparison of the altitude core with PX4 EKF2 on a real log
// (../shared/data/flight/sample_log_small.ulg; skipped when the data is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "baro_altitude/ulog_altitude_compare.h"
#include "baro_altitude/ulog_reader.h"

using namespace baro_altitude;

namespace {
std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  if (env && *env) return env;
#ifdef IMU_STACK_DATA_DIR
  return IMU_STACK_DATA_DIR;
#else
  return "";
#endif
}
std::string samplePath() { return dataDir() + "/flight/sample_log_small.ulg"; }
bool exists(const std::string& p) { return std::ifstream(p).good(); }
}  // namespace

TEST(ULogReader, RejectsWhatIsNotULog) {
  const std::string path = ::testing::TempDir() + "/baro_not_ulog.ulg";
  std::ofstream(path) << "this is not a ULog file at all";
  ULogReader r;
  EXPECT_FALSE(r.open(path));
  EXPECT_NE(r.error().find("magic"), std::string::npos);
  EXPECT_FALSE(r.open(::testing::TempDir() + "/baro_does_not_exist.ulg"));
}

// A ULog file in memory: header, then {uint16 size, type, payload} messages.
struct ULogBytes {
  std::vector<uint8_t> bytes{'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 1, 0, 0, 0, 0, 0, 0, 0, 0};
  ULogBytes& message(char type, const std::string& payload) {
    const uint16_t n = static_cast<uint16_t>(payload.size());
    bytes.push_back(static_cast<uint8_t>(n & 0xff));
    bytes.push_back(static_cast<uint8_t>(n >> 8));
    bytes.push_back(static_cast<uint8_t>(type));
    bytes.insert(bytes.end(), payload.begin(), payload.end());
    return *this;
  }
  // 'A': multi_id 0, msg_id 1
  ULogBytes& subscribe(const std::string& topic) { return message('A', std::string("\0\1\0", 3) + topic); }
  ULogBytes& data(const std::string& record) { return message('D', std::string("\1\0", 2) + record); }
};

TEST(ULogReader, ArrayCountsAreCappedByTheMessageSize) {
  // a 100-byte file that declares two billion elements: refused at once, not expanded
  for (const char* format : {"t:uint64_t timestamp;float[2000000000] x", "t:uint64_t timestamp;n[2000000000] x",
                             "t:uint64_t timestamp;float[99999999999999999999999] x", "t:float[] x",
                             "t:float[-3] x", "t:float[2]junk x", "t:uint8_t[65534] x"}) {
    SCOPED_TRACE(format);
    ULogBytes f;
    f.message('F', "n:uint8_t a;uint8_t b").message('F', format).subscribe("t");
    ULogReader r;
    EXPECT_FALSE(r.parse(f.bytes));
    EXPECT_NE(r.error().find("no usable format"), std::string::npos) << r.error();
  }
  ULogBytes ok;  // the largest record a D message can carry is still accepted
  ok.message('F', "t:uint64_t timestamp;uint8_t[65525] x").subscribe("t");
  ULogReader r;
  EXPECT_TRUE(r.parse(ok.bytes)) << r.error();
}

TEST(ULogReader, EmptyAndRunawayNestedFormatsAreRefused) {
  ULogBytes empty;  // a nested format of no bytes would make any element count free
  empty.message('F', "e:").message('F', "t:uint64_t timestamp;e[60000] x").subscribe("t");
  ULogReader r;
  EXPECT_FALSE(r.parse(empty.bytes));
  // Each subscription expands its format again: thousands of them over one large
  // format stop at the file's budget instead of running for minutes.
  ULogBytes many;
  many.message('F', "b:uint8_t x").message('F', "t:b[60000] y");
  for (int i = 0; i < 100; ++i) many.subscribe("t");
  EXPECT_FALSE(r.parse(many.bytes));
  EXPECT_NE(r.error().find("expand"), std::string::npos) << r.error();
}

TEST(ULogReader, TimestampIsNeverACastOfNaN) {
  ULogBytes f;
  const float nan = std::nanf(""), negative = -5.0f, fine = 1234.0f;
  std::string records[3];
  for (int k = 0; k < 3; ++k) records[k].assign(reinterpret_cast<const char*>(k == 0 ? &nan : k == 1 ? &negative : &fine), 4);
  f.message('F', "t:float timestamp").subscribe("t").data(records[0]).data(records[1]).data(records[2]).data("");
  ULogReader r;
  ASSERT_TRUE(r.parse(f.bytes)) << r.error();
  const auto* t = r.topic("t");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->size(), 4u);
  EXPECT_EQ(t->timestamp(0), 0u);     // NaN
  EXPECT_EQ(t->timestamp(1), 0u);     // negative
  EXPECT_EQ(t->timestamp(2), 1234u);
  EXPECT_EQ(t->timestamp(3), 0u);     // cut off
  EXPECT_EQ(t->timestamp(99), 0u);    // no such record
  // uint64_t timestamps are read as logged, beyond double's 53 bits
  ULogBytes u;
  const uint64_t big = (uint64_t{1} << 60) + 1;
  u.message('F', "t:uint64_t timestamp").subscribe("t").data(std::string(reinterpret_cast<const char*>(&big), 8));
  ASSERT_TRUE(r.parse(u.bytes)) << r.error();
  EXPECT_EQ(r.topic("t")->timestamp(0), big);
}

TEST(ULogReader, ReadsTheSampleLog) {
  if (!exists(samplePath())) GTEST_SKIP() << "no data at " << samplePath() << " (set IMU_STACK_DATA_DIR)";
  ULogReader r;
  ASSERT_TRUE(r.open(samplePath())) << r.error();
  EXPECT_EQ(r.version(), 1);
  const auto* air = r.topic("vehicle_air_data");
  const auto* gps = r.topic("vehicle_gps_position");
  const auto* lpos = r.topic("vehicle_local_position");
  ASSERT_TRUE(air && gps && lpos);
  EXPECT_EQ(air->size(), 120u);
  EXPECT_EQ(gps->size(), 32u);
  EXPECT_EQ(lpos->size(), 636u);
  EXPECT_EQ(r.topic("vehicle_air_data", 1), nullptr);
  // First barometer record: 100294.49 Pa at 36.37 degC, 86.15 m in PX4's own conversion.
  EXPECT_NEAR(air->value(0, "baro_pressure_pa"), 100294.49, 0.01);
  EXPECT_NEAR(air->value(0, "baro_temp_celcius"), 36.37, 0.01);
  EXPECT_NEAR(air->value(0, "baro_alt_meter"), 86.15, 0.01);
  EXPECT_EQ(air->timestamp(0), 20328449u);
  EXPECT_EQ(gps->value(0, "fix_type"), 3.0);
  EXPECT_EQ(gps->value(0, "alt"), 66814.0);  // mm MSL
  EXPECT_TRUE(std::isnan(air->value(0, "no_such_field")));
  // Timestamps increase within a topic.
  for (size_t i = 1; i < lpos->size(); ++i) ASSERT_GT(lpos->timestamp(i), lpos->timestamp(i - 1));
}

TEST(ULogReader, SurvivesATruncatedLog) {
  if (!exists(samplePath())) GTEST_SKIP() << "no data at " << samplePath() << " (set IMU_STACK_DATA_DIR)";
  std::ifstream in(samplePath(), std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string path = ::testing::TempDir() + "/baro_truncated.ulg";
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2 + 7));
  ULogReader r;
  ASSERT_TRUE(r.open(path)) << r.error();
  const auto* air = r.topic("vehicle_air_data");
  ASSERT_NE(air, nullptr);
  EXPECT_GT(air->size(), 0u);
  EXPECT_LT(air->size(), 120u);
}

TEST(UlogAltitude, FusedAltitudeFollowsEkf2) {
  if (!exists(samplePath())) GTEST_SKIP() << "no data at " << samplePath() << " (set IMU_STACK_DATA_DIR)";
  ULogReader log;
  ASSERT_TRUE(log.open(samplePath())) << log.error();
  const UlogComparison r = compareWithEkf2(log, ulogReplayConfig());
  ASSERT_TRUE(r.ok) << r.error;
  std::printf("sample_log_small: %u outputs over %.2f s, RMSE vs EKF2: fused %.3f m, baro-only %.3f m, GPS %.3f m\n",
              r.outputs, r.duration_s, r.fused_rmse_m, r.baro_rmse_m, r.gps_rmse_m);
  EXPECT_EQ(r.rejected_inputs, 0u);
  EXPECT_GT(r.outputs, 100u);
  // Measured 0.554 m (fused), 0.592 m (barometer only), 1.89 m (GPS), worst 0.85 m on this 1 m hop.
  EXPECT_LT(r.fused_rmse_m, 0.65);
  EXPECT_LT(r.fused_rmse_m, r.gps_rmse_m);
  EXPECT_LT(r.fused_max_abs_m, 1.0);

  // The same with the GPS correlated-error state as config/altitude.yaml sets it.
  auto c = ulogReplayConfig();
  c.kalman.gps_error_tau_s = 120.0;
  c.kalman.gps_error_correlated_fraction = 0.1;
  const UlogComparison g = compareWithEkf2(log, c);
  ASSERT_TRUE(g.ok) << g.error;
  std::printf("with the GPS error state (120 s, 0.1): fused %.3f m, worst %.3f m\n", g.fused_rmse_m, g.fused_max_abs_m);
  EXPECT_LT(g.fused_rmse_m, 0.65);
  EXPECT_LT(g.fused_max_abs_m, 1.0);
}

TEST(UlogAltitude, IsaMatchesPx4BarometricAltitude) {
  // PX4 logs its own ISA altitude of each pressure (QNH 1013.25 hPa): ours agrees.
  if (!exists(samplePath())) GTEST_SKIP() << "no data at " << samplePath() << " (set IMU_STACK_DATA_DIR)";
  ULogReader log;
  ASSERT_TRUE(log.open(samplePath())) << log.error();
  const auto* air = log.topic("vehicle_air_data");
  ASSERT_NE(air, nullptr);
  double worst = 0.0;
  for (size_t i = 0; i < air->size(); ++i) {
    const double ours = isa::altitudeFromQnh(air->value(i, "baro_pressure_pa"), isa::kSeaLevelPressurePa);
    worst = std::fmax(worst, std::fabs(ours - air->value(i, "baro_alt_meter")));
  }
  std::printf("ISA altitude vs PX4's baro_alt_meter: worst difference %.4f m over %zu samples\n", worst, air->size());
  EXPECT_LT(worst, 0.05);
}
