// Gyroscope offset and gain (thesis 3.38), barometer temperature coefficient and
// sea-level pressure: simulated recordings with known parameters, and the real
// unmoved MPU6050 gyro.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <random>

#include "imu_fusion/calibration/barometer_calibration.h"
#include "imu_fusion/calibration/csv_table.h"
#include "imu_fusion/calibration/gyroscope_calibration.h"
#include "imu_fusion/calibration/magnetometer_calibration.h"

using namespace imu_fusion::calibration;

namespace {
std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env && *env ? env : IMU_STACK_DATA_DIR;
}

// Rest 3 s, a smooth turn by angle_deg about `axis` in 4 s, rest 3 s; the sensor reads
// gain_true * rate + bias + noise (deg/s), 400 Hz (the thesis's rate).
void simulateTurn(int axis, double angle_deg, double gain_true, const Eigen::Vector3d& bias, std::mt19937& rng,
                  std::vector<double>& t, std::vector<Eigen::Vector3d>& v) {
  std::normal_distribution<double> g(0, 1);
  const double dt = 1.0 / 400;
  for (int i = 0; i < 4000; ++i) {
    const double now = i * dt;
    Eigen::Vector3d rate = Eigen::Vector3d::Zero();
    if (now >= 3.0 && now < 7.0) {
      const double f = (now - 3.0) / 4.0;  // raised-cosine rate profile, integral = angle
      rate(axis) = angle_deg / 4.0 * (1 - std::cos(2 * M_PI * f));
      rate((axis + 1) % 3) = 5.0 * std::sin(2 * M_PI * f);  // hand wobble, integrates to 0
    }
    t.push_back(now);
    v.push_back(gain_true * rate + bias + 0.2 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
}
}  // namespace

TEST(GyroCalibration, OffsetFromAStillRecording) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d bias(1.5, -0.7, 0.3);
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 2000; ++i) v.push_back(bias + 0.2 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  const GyroOffset o = estimateGyroOffset(v, 1.0);
  ASSERT_TRUE(o.ok) << o.error;
  EXPECT_LT((o.offset - bias).norm(), 0.02);
  // Motion in it: refused.
  for (int i = 500; i < 700; ++i) v[i].x() += 40.0 * std::sin(i * 0.05);
  const GyroOffset moved = estimateGyroOffset(v, 1.0);
  EXPECT_FALSE(moved.ok);
  EXPECT_NE(moved.error.find("not still"), std::string::npos) << moved.error;
  EXPECT_FALSE(estimateGyroOffset({v.begin(), v.begin() + 10}, 1.0).ok);  // too few samples
}

TEST(GyroCalibration, GainFromA360DegreeTurnAboutEachAxis) {
  for (int axis = 0; axis < 3; ++axis) {
    std::mt19937 rng(10 + axis);
    const double gain_true = 1.0 + 0.03 * (axis - 1) + 0.012;  // reads 1.2 % .. 4.2 % off
    const Eigen::Vector3d bias(0.8, -1.1, 0.4);
    std::vector<double> t;
    std::vector<Eigen::Vector3d> v;
    simulateTurn(axis, 360.0, gain_true, bias, rng, t, v);
    StillDetectionOptions still;
    still.max_std = 1.0;
    const GyroOffset o = gyroOffsetFromStillSegments(t, v, still, 10.0);
    ASSERT_TRUE(o.ok) << o.error;
    EXPECT_LT((o.offset - bias).norm(), 0.03);
    const GyroGain gg = estimateGyroGain(t, v, o.offset, axis, 360.0);
    ASSERT_TRUE(gg.ok) << gg.error;
    EXPECT_NEAR(gg.gain, 1.0 / gain_true, 1e-3) << "axis " << axis;
    EXPECT_FALSE(gg.reversed);
    EXPECT_LT(std::fabs(gg.integrated((axis + 1) % 3)), 1.0);
  }
}

TEST(GyroCalibration, GainErrors) {
  std::mt19937 rng(3);
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  simulateTurn(2, 180.0, 1.0, Eigen::Vector3d::Zero(), rng, t, v);
  // A 180 deg turn declared as 360 deg (or the wrong axis): refused, not a gain of 2.
  EXPECT_FALSE(estimateGyroGain(t, v, Eigen::Vector3d::Zero(), 2, 360.0).ok);
  EXPECT_FALSE(estimateGyroGain(t, v, Eigen::Vector3d::Zero(), 0, 180.0).ok);
  const GyroGain reversed = estimateGyroGain(t, v, Eigen::Vector3d::Zero(), 2, -180.0);
  ASSERT_TRUE(reversed.ok) << reversed.error;
  EXPECT_TRUE(reversed.reversed);
  EXPECT_NEAR(reversed.gain, 1.0, 2e-3);
  // No rest in the recording: no offset.
  StillDetectionOptions still;
  still.max_std = 1.0;
  std::vector<double> tm(t.begin() + 1300, t.begin() + 2700);
  std::vector<Eigen::Vector3d> vm(v.begin() + 1300, v.begin() + 2700);
  EXPECT_FALSE(gyroOffsetFromStillSegments(tm, vm, still, 10.0).ok);
}

TEST(GyroCalibration, RealUnmovedMpu6050) {
  CsvTable table;
  std::string error;
  if (!readCsvTable(dataDir() + "/magnetometer/unmoved-with-x-pointing-forward/mpu6050_gyroscope.csv", 4, table, error))
    GTEST_SKIP() << "no gyro data (" << error << "), set IMU_STACK_DATA_DIR";
  std::vector<Eigen::Vector3d> v;
  for (const auto& r : table.rows) v.emplace_back(r[1], r[2], r[3]);
  const GyroOffset o = estimateGyroOffset(v, 1.0);
  ASSERT_TRUE(o.ok) << o.error;
  std::printf("[ figures  ] MPU6050 at rest: offset %.3f %.3f %.3f deg/s, std %.3f %.3f %.3f deg/s\n", o.offset(0),
              o.offset(1), o.offset(2), o.std(0), o.std(1), o.std(2));
  EXPECT_LT(o.std.maxCoeff(), 0.5);
  EXPECT_GT(o.offset.norm(), 1.0);  // this part has a clear bias to remove
}

// Real cross-check: the MPU6050's z rate integrated over rotate-ccw-around-z (offset from
// the unmoved recording) against the turn the calibrated HMC5883L heading measured.
TEST(GyroCalibration, RealTurnAgreesWithTheCalibratedMagnetometer) {
  const std::string base = dataDir() + "/magnetometer/";
  CsvTable still, turn, sphere, mag_turn;
  std::string error;
  if (!readCsvTable(base + "unmoved-with-x-pointing-forward/mpu6050_gyroscope.csv", 4, still, error) ||
      !readCsvTable(base + "rotate-ccw-around-z-pointing-up/mpu6050_gyroscope.csv", 4, turn, error) ||
      !readCsvTable(base + "full-sphere/hmc5883l_compass.csv", 4, sphere, error) ||
      !readCsvTable(base + "rotate-ccw-around-z-pointing-up/hmc5883l_compass.csv", 4, mag_turn, error))
    GTEST_SKIP() << "no magnetometer/ data (" << error << "), set IMU_STACK_DATA_DIR";
  auto vectors = [](const CsvTable& t) {
    std::vector<Eigen::Vector3d> v;
    for (const auto& r : t.rows) v.emplace_back(r[1], r[2], r[3]);
    return v;
  };
  const EllipsoidFit fit = fitEllipsoid(vectors(sphere), magnetometerFitOptions());
  ASSERT_TRUE(fit.ok) << fit.error;
  std::vector<double> heading;
  for (const auto& m : vectors(mag_turn)) heading.push_back(horizontalFieldAngleRad(fit.matrix * (m - fit.offset)));
  // The field turns against the body in the sensor frame.
  const double turned_deg = -analyzeAngleSweep(heading).net_sweep_rad * 180.0 / M_PI;
  const GyroOffset o = estimateGyroOffset(vectors(still), 1.0);
  ASSERT_TRUE(o.ok) << o.error;
  std::vector<double> t;
  for (const auto& r : turn.rows) t.push_back(r[0]);
  const GyroGain g = estimateGyroGain(t, vectors(turn), o.offset, 2, turned_deg);
  ASSERT_TRUE(g.ok) << g.error;
  std::printf("[ figures  ] rotate-ccw: magnetometer says %.1f deg, gyro z integrates %.1f deg: gain %.4f\n",
              turned_deg, g.integrated(2), g.gain);
  EXPECT_FALSE(g.reversed);
  EXPECT_NEAR(g.gain, 1.0, 0.03);
}

TEST(BaroCalibration, TemperatureCoefficientFromAWarmUp) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 1);
  const double k_true = -12.5, p20 = 98765.0;  // Pa per degC, Pa at 20 degC
  std::vector<double> p, temp;
  for (int i = 0; i < 3000; ++i) {  // 10 min at 5 Hz, warming 18 -> 31 degC exponentially
    const double tc = 18.0 + 13.0 * (1 - std::exp(-i / 900.0)) + 0.05 * g(rng);
    temp.push_back(tc);
    p.push_back(p20 + k_true * (tc - 20.0) + 3.0 * g(rng));
  }
  const BaroTemperatureFit f = fitBaroTemperatureCoefficient(p, temp, 20.0);
  ASSERT_TRUE(f.ok) << f.error;
  EXPECT_NEAR(f.coefficient_pa_per_degc, k_true, 0.1);
  EXPECT_NEAR(f.pressure_at_reference_pa, p20, 0.5);
  EXPECT_GT(f.r_squared, 0.95);
  EXPECT_NEAR(f.residual_std_pa, 3.0, 0.3);
  // No warm-up: a clear error.
  std::vector<double> flat(temp.size(), 24.0);
  for (auto& x : flat) x += 0.05 * g(rng);
  const BaroTemperatureFit none = fitBaroTemperatureCoefficient(p, flat, 20.0);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.error.find("warm"), std::string::npos) << none.error;
}

// A warm-up while the weather drifts (-3 hPa/h): the line alone mistakes the drift for
// the sensor; with the trend beside it both come back.
TEST(BaroCalibration, WeatherTrendTakenApartFromTheWarmUp) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double k_true = 1.5, trend_true = -300.0 / 3600.0, p20 = 98000.0;
  std::vector<double> p, temp, time;
  for (int i = 0; i < 25000; ++i) {
    const double s = i / 30.0;  // 30 Hz for about 14 minutes
    const double tc = std::round((12.0 + 10.0 * (1.0 - std::exp(-s / 120.0)) + 0.05 * g(rng)) * 10.0) / 10.0;
    time.push_back(s);
    temp.push_back(tc);
    p.push_back(p20 + k_true * (tc - 20.0) + trend_true * (s - 400.0) + 3.0 * g(rng));
  }
  const BaroTemperatureFit line = fitBaroTemperatureCoefficient(p, temp, 20.0);
  ASSERT_TRUE(line.ok) << line.error;
  EXPECT_GT(std::fabs(line.coefficient_pa_per_degc - k_true), 1.0);
  const BaroTemperatureFit f = fitBaroTemperatureAndTrend(p, temp, time, 20.0);
  ASSERT_TRUE(f.ok) << f.error;
  EXPECT_NEAR(f.coefficient_pa_per_degc, k_true, 0.1);
  EXPECT_NEAR(f.trend_pa_per_s, trend_true, 0.002);
  EXPECT_NEAR(f.residual_std_pa, 3.0, 0.3);
  // a temperature that only rises linearly cannot be told from the weather
  std::vector<double> linear(temp.size());
  for (size_t i = 0; i < linear.size(); ++i) linear[i] = 12.0 + 0.01 * time[i];
  const BaroTemperatureFit ramp = fitBaroTemperatureAndTrend(p, linear, time, 20.0);
  EXPECT_FALSE(ramp.ok);
  EXPECT_NE(ramp.error.find("in step with time"), std::string::npos) << ramp.error;
}

TEST(BaroCalibration, SeaLevelPressureFromAKnownAltitude) {
  // ISA: 89874.6 Pa at 1000 m for 101325 Pa at sea level.
  EXPECT_NEAR(seaLevelPressurePa(89874.6, 1000.0), 101325.0, 2.0);
  EXPECT_NEAR(pressureAltitudeM(89874.6, 101325.0), 1000.0, 0.2);
  const double qnh = seaLevelPressurePa(97000.0, 250.0);
  EXPECT_NEAR(pressureAltitudeM(97000.0, qnh), 250.0, 1e-6);
  EXPECT_TRUE(std::isnan(seaLevelPressurePa(5.0, 100.0)));
  EXPECT_TRUE(std::isnan(seaLevelPressurePa(100000.0, 20000.0)));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
