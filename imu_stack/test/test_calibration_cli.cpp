// The user's command, end to end: scripts/calibrate runs calibrate_tool, prints one JSON
// line and writes the calibration YAML, which imu_board_driver's loader must accept and
// turn into the same calibrated values.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <iterator>

#include "imu_board_driver/calibration.h"

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env && *env ? env : IMU_STACK_DATA_DIR;
}

struct CommandResult {
  int code = -1;
  std::string out;
};

CommandResult runCalibrate(const std::string& args) {
  const std::string cmd = std::string("IMU_CALIBRATE_TOOL='") + CALIBRATE_TOOL + "' /usr/bin/python3 '" +
                          CALIBRATE_SCRIPT + "' " + args + " 2>/dev/null";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) r.out += buf;
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The numbers after "key": [ ... ] (nested brackets flattened), or a single number.
std::vector<double> jsonNumbers(const std::string& json, const std::string& key) {
  std::vector<double> out;
  auto pos = json.find("\"" + key + "\":");
  if (pos == std::string::npos) return out;
  pos += key.size() + 3;
  int depth = 0;
  std::string token;
  for (; pos < json.size(); ++pos) {
    const char c = json[pos];
    if (c == '[') ++depth;
    else if (c == ']') --depth;
    if (c == '[' || c == ']' || c == ',' || c == ' ') {
      if (!token.empty()) out.push_back(std::strtod(token.c_str(), nullptr)), token.clear();
      if (depth == 0 && (c == ',' || c == ']')) break;
    } else {
      token += c;
    }
  }
  if (!token.empty()) out.push_back(std::strtod(token.c_str(), nullptr));
  return out;
}

std::string tempPath(const std::string& name) {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp && *tmp ? tmp : "/tmp") + "/imu_calib_cli_" + std::to_string(getpid()) + "_" + name;
}

const char* kStartYaml =
    "# a calibration file with comments\n"
    "calibration:\n"
    "  gyro:\n"
    "    offset_counts: [1, 2, 3]\n"
    "  baro: {temperature_coefficient_pa_per_degc: -7.5, reference_temperature_degc: 21.0}\n";

}  // namespace

TEST(CalibrateCommand, MagOnTheRealSphereWritesTheDriversYaml) {
  const std::string csv = dataDir() + "/magnetometer/full-sphere/hmc5883l_compass.csv";
  if (!std::ifstream(csv)) GTEST_SKIP() << "no " << csv << " (set IMU_STACK_DATA_DIR)";
  const std::string yaml = tempPath("mag.yaml");
  std::ofstream(yaml) << kStartYaml;
  const CommandResult r = runCalibrate("mag --csv '" + csv + "' --out '" + yaml + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  // One JSON line with the four figures.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const auto offset = jsonNumbers(r.out, "offset"), matrix = jsonNumbers(r.out, "matrix");
  ASSERT_EQ(offset.size(), 3u) << r.out;
  ASSERT_EQ(matrix.size(), 9u) << r.out;
  ASSERT_EQ(jsonNumbers(r.out, "magnitude_spread_pct").size(), 1u);
  EXPECT_LE(jsonNumbers(r.out, "magnitude_spread_pct")[0], 1.0);
  EXPECT_GT(jsonNumbers(r.out, "raw_magnitude_spread_pct")[0], 5.0);

  imu_board::BoardCalibration cal;
  std::string error;
  ASSERT_TRUE(imu_board::loadCalibrationFromYaml(yaml, cal, error)) << error;
  EXPECT_DOUBLE_EQ(cal.baro_temperature_coefficient_pa_per_degc, -7.5);  // other sections kept
  EXPECT_DOUBLE_EQ(cal.gyro.offset_counts[2], 3.0);
  // The driver's tesla = matrix (raw_gauss - offset) * 1e-4 for a raw sample in counts.
  const double raw_counts[3] = {210, -340, 150};
  double si[3];
  cal.mag.apply(raw_counts, si);
  for (int i = 0; i < 3; ++i) {
    double expected = 0;
    for (int j = 0; j < 3; ++j) expected += matrix[3 * i + j] * (raw_counts[j] / 1090.0 - offset[j]);
    EXPECT_NEAR(si[i], expected * 1e-4, 1e-11) << i;
  }
  std::ifstream in(yaml);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# a calibration file with comments"), std::string::npos) << text;
  std::remove(yaml.c_str());
}

TEST(CalibrateCommand, RefusedCalibrationLeavesTheYamlAlone) {
  const std::string yaml = tempPath("refused.yaml"), csv = tempPath("still.csv");
  std::ofstream(yaml) << kStartYaml;
  {
    std::ofstream f(csv);
    f << "t_s,x,y,z\n";
    std::mt19937 rng(1);
    std::normal_distribution<double> g(0, 1);
    for (int i = 0; i < 500; ++i) f << i * 0.01 << ',' << 20 + 0.2 * g(rng) << ',' << -10 + 0.2 * g(rng) << ',' << 40 + 0.2 * g(rng) << '\n';
  }
  const CommandResult r = runCalibrate("mag --unit uT --csv '" + csv + "' --out '" + yaml + "'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  std::ifstream in(yaml);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, kStartYaml);
  EXPECT_EQ(runCalibrate("mag --unit furlongs --csv '" + csv + "'").code, 1);
  std::remove(yaml.c_str());
  std::remove(csv.c_str());
}

TEST(CalibrateCommand, AccPosesInCountsGiveDriverOffsetsAndGains) {
  // Six averaged poses of an ADXL345 in counts: offset (5, -8, 12), 1 g = 256/250/262 counts.
  const std::string csv = tempPath("poses.csv"), yaml = tempPath("acc.yaml");
  const double off[3] = {5, -8, 12}, per_g[3] = {256, 250, 262};
  {
    std::ofstream f(csv);
    f.precision(12);
    f << "x,y,z\n";
    for (int axis = 0; axis < 3; ++axis)
      for (int s = -1; s <= 1; s += 2) {
        double v[3] = {off[0], off[1], off[2]};
        v[axis] += s * per_g[axis] * 9.81 / 9.80665;
        f << v[0] << ',' << v[1] << ',' << v[2] << '\n';
      }
  }
  const CommandResult r = runCalibrate("acc --poses --unit counts --method six --gravity-mps2 9.81 --csv '" + csv + "' --out '" + yaml + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  imu_board::BoardCalibration cal;
  std::string error;
  ASSERT_TRUE(imu_board::loadCalibrationFromYaml(yaml, cal, error)) << error;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cal.accel.offset_counts[i], off[i], 1e-6) << i;
    // gain * scale * counts per g = 9.81 m/s^2 per (local) g.
    EXPECT_NEAR(cal.accel.gain[i] * cal.accel.scale * per_g[i] * 9.81 / 9.80665, 9.81, 1e-6) << i;  // to the 10 digits written
  }
  std::remove(csv.c_str());
  std::remove(yaml.c_str());
}

TEST(CalibrateCommand, GyroInCountsUsesThresholdsInCounts) {
  // ITG-3200 at rest: bias (-21, 4, 9) counts, noise 3 counts (0.2 deg/s); then a 360 deg
  // turn about z read 2 % high.
  const std::string still = tempPath("gyro_still.csv"), turn = tempPath("gyro_turn.csv");
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0, 1);
  {
    std::ofstream f(still);
    f << "t_s,x,y,z\n";
    for (int i = 0; i < 1000; ++i) f << i * 0.01 << ',' << -21 + 3 * g(rng) << ',' << 4 + 3 * g(rng) << ',' << 9 + 3 * g(rng) << '\n';
  }
  {
    std::ofstream f(turn);
    f.precision(10);
    f << "t_s,x,y,z\n";
    for (int i = 0; i < 1000; ++i) {
      const double t = i * 0.01;
      const double rate_dps = (t >= 3 && t < 7) ? 90.0 * (1 - std::cos(2 * M_PI * (t - 3) / 4)) : 0.0;
      f << t << ',' << -21 + 3 * g(rng) << ',' << 4 + 3 * g(rng) << ',' << 9 + 1.02 * 14.375 * rate_dps + 3 * g(rng) << '\n';
    }
  }
  CommandResult r = runCalibrate("gyro --unit counts --csv '" + still + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto offset = jsonNumbers(r.out, "offset");
  ASSERT_EQ(offset.size(), 3u);
  EXPECT_NEAR(offset[0], -21, 0.5);
  EXPECT_NEAR(offset[2], 9, 0.5);
  r = runCalibrate("gyro --unit counts --csv '" + turn + "' --rotation-deg 360 --axis z");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(jsonNumbers(r.out, "axis_gain").size(), 1u) << r.out;
  EXPECT_NEAR(jsonNumbers(r.out, "axis_gain")[0], 1 / 1.02, 0.002);
  std::remove(still.c_str());
  std::remove(turn.c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
