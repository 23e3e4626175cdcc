// Calibration defaults, the formula, and the YAML/map loaders with their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "imu_board_driver/calibration.h"

using namespace imu_board;

TEST(Calibration, DefaultsGiveSiForTheBoardsParts) {
  const BoardCalibration cal;
  double si[3];
  const double accel_raw[3] = {0, 0, 256};  // 256 counts * 3.9 mg = 0.9984 g
  cal.accel.apply(accel_raw, si);
  EXPECT_NEAR(si[2], kStandardGravityMps2, 0.002 * kStandardGravityMps2);
  EXPECT_DOUBLE_EQ(si[2], 256 * 0.0039 * 9.80665);
  EXPECT_EQ(si[0], 0.0);
  const double gyro_raw[3] = {14.375 * 90, 0, 0};  // 90 deg/s
  cal.gyro.apply(gyro_raw, si);
  EXPECT_NEAR(si[0], kPi / 2, 1e-12);
  const double mag_raw[3] = {0, -1090, 545};  // -1 gauss, 0.5 gauss
  cal.mag.apply(mag_raw, si);
  EXPECT_NEAR(si[1], -1e-4, 1e-15);
  EXPECT_NEAR(si[2], 0.5e-4, 1e-15);
  EXPECT_DOUBLE_EQ(cal.compensatePressurePa(101325, 35.0), 101325);  // coefficient 0
}

TEST(Calibration, FormulaOrderOffsetGainSoftIronScaleAxes) {
  SensorCalibration c;
  c.scale = 2.0;
  c.offset_counts[0] = 10;
  c.offset_counts[1] = -5;
  c.gain[0] = 0.5;
  c.gain[2] = 3.0;
  const double m[9] = {1, 0.1, 0, 0, 1, 0, 0, 0, 2};
  for (int i = 0; i < 9; ++i) c.soft_iron[i] = m[i];
  std::string error;
  ASSERT_TRUE(c.axes.parse({"-y", "z", "x"}, error)) << error;
  const double raw[3] = {30, 15, 1};
  // g = (0.5*20, 1*20, 3*1) = (10, 20, 3); soft = (12, 20, 6); *2 = (24, 40, 12)
  double si[3];
  c.apply(raw, si);
  EXPECT_DOUBLE_EQ(si[0], -40);
  EXPECT_DOUBLE_EQ(si[1], 12);
  EXPECT_DOUBLE_EQ(si[2], 24);
}

TEST(Calibration, AxisMapValidation) {
  AxisMap a;
  std::string error;
  EXPECT_TRUE(a.parse({"x", "-y", "-z"}, error));
  EXPECT_EQ(a.names(), (std::vector<std::string>{"x", "-y", "-z"}));
  EXPECT_TRUE(a.parse({"+Y", "X", "-z"}, error));
  EXPECT_EQ(a.names(), (std::vector<std::string>{"y", "x", "-z"}));
  EXPECT_FALSE(a.parse({"x", "x", "z"}, error));
  EXPECT_NE(error.find("twice"), std::string::npos) << error;
  EXPECT_FALSE(a.parse({"x", "y"}, error));
  EXPECT_FALSE(a.parse({"x", "y", "w"}, error));
  EXPECT_FALSE(a.parse({"x", "y", "--z"}, error));
  EXPECT_EQ(a.names(), (std::vector<std::string>{"y", "x", "-z"}));  // untouched on error
}

TEST(Calibration, PressureTemperatureCompensation) {
  BoardCalibration cal;
  cal.baro_temperature_coefficient_pa_per_degc = 2.5;
  cal.baro_reference_temperature_degc = 20.0;
  EXPECT_DOUBLE_EQ(cal.compensatePressurePa(100000, 30.0), 100000 - 25.0);
  EXPECT_DOUBLE_EQ(cal.compensatePressurePa(100000, 20.0), 100000);
}

TEST(CalibrationYaml, ShippedFileEqualsDefaults) {
  BoardCalibration cal;
  cal.accel.scale = 1;  // must be overwritten by the file
  std::string error;
  ASSERT_TRUE(loadCalibrationFromYaml(IMU_BOARD_CALIBRATION_YAML, cal, error)) << error;
  const BoardCalibration defaults;
  EXPECT_DOUBLE_EQ(cal.accel.scale, defaults.accel.scale);
  EXPECT_DOUBLE_EQ(cal.gyro.scale, defaults.gyro.scale);
  EXPECT_DOUBLE_EQ(cal.mag.scale, defaults.mag.scale);
  EXPECT_DOUBLE_EQ(cal.baro_reference_temperature_degc, 20.0);
}

TEST(CalibrationYaml, LoadsEveryKey) {
  const char* yaml = R"(
calibration:
  accel: {scale_mps2_per_count: 0.04, offset_counts: [1, 2, 3], gain: [1.01, 0.99, 1.0], axes: [x, -y, -z]}
  gyro:  {scale_radps_per_count: 0.001, offset_counts: [-4, 5.5, 6], axes: [y, x, -z]}
  mag:   {scale_tesla_per_count: 1.0e-7, offset_counts: [100, -50, 20], soft_iron: [1.1, 0.02, 0, 0.02, 0.9, 0, 0, 0, 1], axes: [x, y, z]}
  baro:  {temperature_coefficient_pa_per_degc: -1.5, reference_temperature_degc: 25}
)";
  BoardCalibration cal;
  std::string error;
  ASSERT_TRUE(loadCalibrationFromYamlString(yaml, cal, error)) << error;
  EXPECT_DOUBLE_EQ(cal.accel.scale, 0.04);
  EXPECT_DOUBLE_EQ(cal.accel.offset_counts[2], 3);
  EXPECT_DOUBLE_EQ(cal.accel.gain[0], 1.01);
  EXPECT_EQ(cal.accel.axes.names(), (std::vector<std::string>{"x", "-y", "-z"}));
  EXPECT_DOUBLE_EQ(cal.gyro.offset_counts[1], 5.5);
  EXPECT_DOUBLE_EQ(cal.gyro.gain[1], 1.0);  // not given: default
  EXPECT_DOUBLE_EQ(cal.mag.soft_iron[1], 0.02);
  EXPECT_DOUBLE_EQ(cal.mag.offset_counts[0], 100);
  EXPECT_DOUBLE_EQ(cal.baro_temperature_coefficient_pa_per_degc, -1.5);
  EXPECT_DOUBLE_EQ(cal.baro_reference_temperature_degc, 25);
}

TEST(CalibrationYaml, ErrorsNameTheKeyAndLeaveCalibrationUntouched) {
  struct Case {
    const char* yaml;
    const char* must_mention;
  };
  const Case cases[] = {
      {"calibration: {accel: {offset_counts: [0, .nan, 0]}}", "accel/offset_counts"},
      {"calibration: {gyro: {scale_radps_per_count: .inf}}", "gyro/scale_radps_per_count"},
      {"calibration: {accel: {gain: [1, 1]}}", "accel/gain"},
      {"calibration: {accel: {gain: [1, 0, 1]}}", "accel/gain"},
      {"calibration: {mag: {soft_iron: [1, 0, 0, 0, 1, 0]}}", "mag/soft_iron"},
      {"calibration: {mag: {soft_iron: [1, 2, 3, 2, 4, 6, 0, 0, 1]}}", "singular"},
      {"calibration: {mag: {axes: [x, y, y]}}", "mag/axes"},
      {"calibration: {mag: {axes: [x, y, q]}}", "mag/axes"},
      {"calibration: {mag: {scale_tesla_per_count: 0}}", "mag/scale_tesla_per_count"},
      {"calibration: {accel: {scale: 1}}", "accel/scale"},
      {"calibration: {accel: {offset_counts: [0, abc, 0]}}", "accel/offset_counts"},
      {"calibration: {accel: {axes: [1, 2, 3]}}", "accel/axes"},
      {"calibration: {compass: {}}", "compass"},
      {"accel: {}", "calibration"},
      {"calibration: {accel: [1, 2", "calibration YAML"},
  };
  for (const Case& c : cases) {
    BoardCalibration cal;
    cal.accel.offset_counts[0] = 42;  // a marker that must survive any error
    std::string error;
    EXPECT_FALSE(loadCalibrationFromYamlString(c.yaml, cal, error)) << c.yaml;
    EXPECT_NE(error.find(c.must_mention), std::string::npos) << c.yaml << " -> " << error;
    EXPECT_EQ(cal.accel.offset_counts[0], 42) << c.yaml;
  }
  BoardCalibration cal;
  std::string error;
  EXPECT_FALSE(loadCalibrationFromYaml("/nonexistent/calibration.yaml", cal, error));
  EXPECT_NE(error.find("/nonexistent/calibration.yaml"), std::string::npos) << error;
}

TEST(CalibrationValues, MapWithTheSameKeys) {
  CalibrationValues v;
  v.numbers["accel/offset_counts"] = {1, 2, 3};
  v.numbers["baro/reference_temperature_degc"] = {15};
  v.words["gyro/axes"] = {"-x", "-y", "z"};
  BoardCalibration cal;
  std::string error;
  ASSERT_TRUE(loadCalibrationFromValues(v, cal, error)) << error;
  EXPECT_EQ(cal.accel.offset_counts[1], 2);
  EXPECT_EQ(cal.baro_reference_temperature_degc, 15);
  EXPECT_EQ(cal.gyro.axes.sign[0], -1);
  v.numbers["gyro/axes"] = {1, 2, 3};
  EXPECT_FALSE(loadCalibrationFromValues(v, cal, error));
  EXPECT_NE(error.find("gyro/axes"), std::string::npos);
  // Every listed key is accepted with its count.
  CalibrationValues all;
  for (const auto& k : calibrationKeys()) {
    if (k.words) {
      all.words[k.key] = {"x", "y", "z"};
    } else {
      std::vector<double> ones(static_cast<size_t>(k.count), 0.0);
      if (k.count == 9) ones = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      if (k.count == 1) ones = {1.0};
      if (k.count == 3) ones = {1, 1, 1};
      all.numbers[k.key] = ones;
    }
  }
  EXPECT_EQ(calibrationKeys().size(), 17u);
  EXPECT_TRUE(loadCalibrationFromValues(all, cal, error)) << error;
}

// Found by fuzz_calibration_loader (test/fuzz/regressions/fuzz_calibration_loader/):
// finite values whose product overflows were accepted, and the driver would then
// publish infinities for ordinary raw counts. Large but usable values still load.
TEST(CalibrationYaml, ValuesThatOverflowToInfinityAreRefused) {
  const char* refused[][2] = {
      {"calibration: {accel: {scale_mps2_per_count: 1e308}}", "calibration/accel"},
      {"calibration: {gyro: {gain: [1e300, 1, 1], scale_radps_per_count: 1e10}}", "calibration/gyro"},
      {"calibration: {mag: {offset_counts: [-1.7e308, 0, 0], gain: [2, 1, 1]}}", "calibration/mag"},
      {"calibration: {mag: {soft_iron: [1e300, 0, 0, 0, 1e300, 0, 0, 0, 1e300], scale_tesla_per_count: 1e10}}",
       "calibration/mag"},
      {"calibration: {baro: {temperature_coefficient_pa_per_degc: 1e307, reference_temperature_degc: -1e307}}", "calibration/baro"},
  };
  for (const auto& c : refused) {
    BoardCalibration cal;
    cal.accel.offset_counts[0] = 42;
    std::string error;
    EXPECT_FALSE(loadCalibrationFromYamlString(c[0], cal, error)) << c[0];
    EXPECT_NE(error.find(c[1]), std::string::npos) << c[0] << " -> " << error;
    EXPECT_EQ(cal.accel.offset_counts[0], 42) << c[0];
  }
  BoardCalibration cal;
  std::string error;
  EXPECT_TRUE(loadCalibrationFromYamlString(
      "calibration: {accel: {scale_mps2_per_count: 1e6, offset_counts: [1e9, 0, 0]}}", cal, error))
      << error;
  double si[3];
  const double raw[3] = {32767, -32768, 0};
  cal.accel.apply(raw, si);
  EXPECT_TRUE(std::isfinite(si[0]) && std::isfinite(si[1]) && std::isfinite(si[2]));
}
