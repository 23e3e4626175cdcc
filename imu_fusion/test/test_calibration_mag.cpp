// Magnetometer calibration: a real HMC5883L (shared/data/magnetometer), simulated
// distortions with known parameters, and degenerate recordings.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>

#include "imu_fusion/calibration/csv_table.h"
#include "imu_fusion/calibration/ellipsoid_fit.h"
#include "imu_fusion/calibration/magnetometer_calibration.h"

using namespace imu_fusion::calibration;

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env && *env ? env : IMU_STACK_DATA_DIR;
}

bool loadMag(const std::string& recording, std::vector<Eigen::Vector3d>& out) {
  CsvTable t;
  std::string error;
  if (!readCsvTable(dataDir() + "/magnetometer/" + recording + "/hmc5883l_compass.csv", 4, t, error)) return false;
  for (const auto& r : t.rows) out.emplace_back(r[1], r[2], r[3]);
  return true;
}

#define LOAD_OR_SKIP(name, vec)                                                                  \
  std::vector<Eigen::Vector3d> vec;                                                              \
  if (!loadMag(name, vec))                                                                       \
    GTEST_SKIP() << "no magnetometer data in " << dataDir() << "/magnetometer/" << name          \
                 << " (set IMU_STACK_DATA_DIR)";

// Random SPD soft-iron matrix: random rotation, eigenvalues in [lo, hi].
Eigen::Matrix3d randomSoftIron(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::normal_distribution<double> n(0, 1);
  const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  return r * Eigen::Vector3d(u(rng), u(rng), u(rng)).asDiagonal() * r.transpose();
}

// Readings of a field of magnitude b seen in random orientations, distorted:
// raw = soft * v + offset + noise.
std::vector<Eigen::Vector3d> simulate(std::mt19937& rng, std::size_t n, double b, const Eigen::Matrix3d& soft,
                                      const Eigen::Vector3d& offset, double noise) {
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    out.push_back(soft * (b * dir) + offset + noise * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  return out;
}

// The fit's matrix must equal soft^-1 up to its scale; relative Frobenius error.
double matrixError(const Eigen::Matrix3d& fitted, const Eigen::Matrix3d& soft) {
  const Eigen::Matrix3d expected = soft.inverse();
  const double c = fitted.norm() / expected.norm();
  return (fitted / c - expected).norm() / expected.norm();
}

}  // namespace

TEST(MagCalibrationRealData, FullSphereMagnitudeSpreadBelowOnePercent) {
  LOAD_OR_SKIP("full-sphere", raw);
  const EllipsoidFit fit = fitEllipsoid(raw, magnetometerFitOptions());
  ASSERT_TRUE(fit.ok) << fit.error;
  const EllipsoidFit minmax = fitHardIronMinMax(raw);
  ASSERT_TRUE(minmax.ok) << minmax.error;
  std::printf("[ figures  ] full-sphere HMC5883L, %zu points: |B| spread raw %.2f %%, min/max hard iron %.2f %%, "
              "ellipsoid %.3f %% (%zu outliers dropped), field %.4f gauss\n",
              raw.size(), fit.raw_magnitude_spread_pct, minmax.magnitude_spread_pct, fit.magnitude_spread_pct,
              fit.outliers_dropped, fit.radius);
  EXPECT_LE(fit.magnitude_spread_pct, 1.0);
  EXPECT_GT(fit.raw_magnitude_spread_pct, 5.0);  // the data really needed calibrating
  EXPECT_LT(minmax.magnitude_spread_pct, fit.raw_magnitude_spread_pct);
  EXPECT_LE(fit.outliers_dropped, raw.size() / 100);
  EXPECT_LT(fit.offset_uncertainty, 0.005);
  // Over all points, outliers included, it stays below 1 % too.
  EXPECT_LE(magnitudeSpreadPct(raw, fit.offset, fit.matrix), 1.0);
  // Magnitude preserved: calibrated mean |B| equals the mean |raw - offset|.
  double raw_mean = 0, cal_mean = 0;
  for (const auto& x : raw) raw_mean += (x - fit.offset).norm(), cal_mean += (fit.matrix * (x - fit.offset)).norm();
  EXPECT_NEAR(cal_mean / raw_mean, 1.0, 1e-4);  // exact over the inliers
  EXPECT_TRUE((fit.matrix - fit.matrix.transpose()).norm() < 1e-12);
}

// Heading sweep: atan2(y, x) of the calibrated field, unwrapped (jumps above 180 deg
// are wraps). "Covers 360 deg monotonically" = the net sweep is at least 360 deg and
// the largest reversal against the net direction (drop from the running extreme) is
// at most 15 deg: the hand-held recording pauses and settles back at its end.
TEST(MagCalibrationRealData, RotationAboutVerticalGivesMonotonicHeading) {
  LOAD_OR_SKIP("full-sphere", sphere);
  LOAD_OR_SKIP("rotate-ccw-around-z-pointing-up", turn);
  const EllipsoidFit fit = fitEllipsoid(sphere, magnetometerFitOptions());
  ASSERT_TRUE(fit.ok) << fit.error;
  std::vector<double> calibrated, raw;
  for (const auto& x : turn) {
    calibrated.push_back(horizontalFieldAngleRad(fit.matrix * (x - fit.offset)));
    raw.push_back(horizontalFieldAngleRad(x));
  }
  const AngleSweep cal = analyzeAngleSweep(calibrated), unc = analyzeAngleSweep(raw);
  const double deg = 180.0 / M_PI;
  std::printf("[ figures  ] rotate-ccw-around-z: calibrated heading sweep %.1f deg, largest reversal %.1f deg; "
              "raw: sweep %.1f deg, reversal %.1f deg\n",
              cal.net_sweep_rad * deg, cal.max_reversal_rad * deg, unc.net_sweep_rad * deg,
              unc.max_reversal_rad * deg);
  EXPECT_TRUE(cal.coversMonotonically(2 * M_PI, 15.0 / deg));
  EXPECT_GE(std::fabs(cal.net_sweep_rad), 2 * M_PI);
  EXPECT_LE(cal.max_reversal_rad, 15.0 / deg);
  // Uncalibrated, the hard iron wrecks it (so the test can tell).
  EXPECT_FALSE(unc.coversMonotonically(2 * M_PI, 15.0 / deg));
}

TEST(MagCalibrationRealData, UnmovedBoardIsRejected) {
  LOAD_OR_SKIP("unmoved-with-x-pointing-forward", still);
  const EllipsoidFit fit = fitEllipsoid(still, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("barely moved"), std::string::npos) << fit.error;
  const EllipsoidFit minmax = fitHardIronMinMax(still);
  EXPECT_FALSE(minmax.ok);
  EXPECT_NE(minmax.error.find("barely changed"), std::string::npos) << minmax.error;
}

TEST(MagCalibrationRealData, PlanarRotationIsRejectedForTheFullEllipsoid) {
  LOAD_OR_SKIP("rotate-ccw-around-z-pointing-up", turn);
  const EllipsoidFit fit = fitEllipsoid(turn, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("plane"), std::string::npos) << fit.error;
  EXPECT_FALSE(fitHardIronMinMax(turn).ok);  // z never pointed along the field
}

TEST(MagCalibrationSimulated, KnownDistortionRecoveredWithinOnePercent) {
  std::mt19937 rng(7);
  Eigen::Matrix3d soft;
  soft << 1.20, 0.08, -0.05,
          0.08, 0.90, 0.10,
         -0.05, 0.10, 1.05;
  const Eigen::Vector3d offset(0.12, -0.30, 0.07);  // gauss
  const double b = 0.5;
  const auto raw = simulate(rng, 3000, b, soft, offset, 0.003);
  const EllipsoidFit fit = fitEllipsoid(raw, magnetometerFitOptions());
  ASSERT_TRUE(fit.ok) << fit.error;
  const Eigen::Matrix3d expected = soft.inverse() * (fit.matrix.norm() / soft.inverse().norm());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fit.offset(i), offset(i), 0.01 * offset.norm()) << "offset " << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(fit.matrix(i, j), expected(i, j), 0.01 * expected.norm()) << "matrix " << i << j;
  }
  EXPECT_LT(matrixError(fit.matrix, soft), 0.01);
  EXPECT_LT(fit.magnitude_spread_pct, 1.0);
  EXPECT_EQ(fit.outliers_dropped, 0u);
}

// Distortions the fit was not tuned on: random soft iron (eigenvalues 0.6..1.6, any
// orientation), offsets up to 2x the field (the origin then lies outside the ellipsoid),
// three units of very different size.
TEST(MagCalibrationSimulated, RandomDistortionsInAnyUnit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const double units[3] = {1.0 /* gauss */, 100.0 /* uT */, 1090.0 /* counts */};
  for (int trial = 0; trial < 12; ++trial) {
    const double unit = units[trial % 3];
    const double b = 0.45 * unit;
    const Eigen::Matrix3d soft = randomSoftIron(rng, 0.6, 1.6);
    const Eigen::Vector3d offset = 2.0 * b * Eigen::Vector3d(u(rng), u(rng), u(rng)) / std::sqrt(3.0);
    const auto raw = simulate(rng, 2000, b, soft, offset, 0.004 * b);
    const EllipsoidFit fit = fitEllipsoid(raw, magnetometerFitOptions());
    ASSERT_TRUE(fit.ok) << "trial " << trial << ": " << fit.error;
    EXPECT_LT((fit.offset - offset).norm(), 0.01 * b) << "trial " << trial;
    EXPECT_LT(matrixError(fit.matrix, soft), 0.01) << "trial " << trial;
    EXPECT_LT(fit.magnitude_spread_pct, 1.0) << "trial " << trial;
  }
}

TEST(MagCalibrationSimulated, SpikesAreDroppedAndDoNotBiasTheFit) {
  std::mt19937 rng(3);
  const Eigen::Matrix3d soft = randomSoftIron(rng, 0.8, 1.3);
  const Eigen::Vector3d offset(-0.2, 0.15, 0.3);
  auto raw = simulate(rng, 3000, 0.5, soft, offset, 0.002);
  const auto clean = raw;
  std::uniform_int_distribution<std::size_t> pick(0, raw.size() - 1);
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 15; ++k) raw[pick(rng)] += 0.5 * Eigen::Vector3d(g(rng), g(rng), g(rng));  // 0.5 % spikes
  const EllipsoidFit fit = fitEllipsoid(raw, magnetometerFitOptions());
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_GE(fit.outliers_dropped, 10u);
  std::printf("[ figures  ] 15 spikes in 3000 points: %zu dropped, spread %.3f %% (on the clean points %.3f %%)\n", fit.outliers_dropped, fit.magnitude_spread_pct, magnitudeSpreadPct(clean, fit.offset, fit.matrix));
  EXPECT_LT((fit.offset - offset).norm(), 0.005);
  EXPECT_LT(matrixError(fit.matrix, soft), 0.01);
  EXPECT_LT(fit.magnitude_spread_pct, 1.0);
}

TEST(MagCalibrationSimulated, DegenerateDataGetsAClearError) {
  std::mt19937 rng(5);
  const Eigen::Matrix3d soft = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d offset(0.1, 0.1, 0.1);
  // Too few points.
  auto few = simulate(rng, 20, 0.5, soft, offset, 0.002);
  EllipsoidFit fit = fitEllipsoid(few, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("too few"), std::string::npos) << fit.error;
  // A board that never moved.
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> still;
  for (int i = 0; i < 2000; ++i) still.push_back(Eigen::Vector3d(0.2, -0.1, -0.4) + 0.002 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  fit = fitEllipsoid(still, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("barely moved"), std::string::npos) << fit.error;
  // Rotation about one axis only: the readings lie on a circle.
  std::vector<Eigen::Vector3d> circle;
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * M_PI * i / 500.0;
    circle.push_back(offset + Eigen::Vector3d(0.3 * std::cos(a), 0.3 * std::sin(a), -0.4) +
                     0.002 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  fit = fitEllipsoid(circle, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("plane"), std::string::npos) << fit.error;
  // A still board with a very noisy sensor: a cloud around one reading, 10 % noise.
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 2000; ++i) cloud.push_back(Eigen::Vector3d(0.2, -0.1, -0.4) + 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  fit = fitEllipsoid(cloud, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_TRUE(fit.error.find("do not lie on an ellipsoid") != std::string::npos ||
              fit.error.find("pin the offset down") != std::string::npos) << fit.error;
  EXPECT_FALSE(fitHardIronMinMax(cloud).ok);
  // A cap of orientations (within 40 deg of +z: the board never turned over): the
  // offset is not determined, the fit is refused rather than extrapolated.
  std::vector<Eigen::Vector3d> cap;
  while (cap.size() < 1000) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    if (dir.z() > std::cos(40 * M_PI / 180)) cap.push_back(offset + 0.5 * dir + 0.003 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
  }
  fit = fitEllipsoid(cap, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("pin the offset down"), std::string::npos) << fit.error;
  // Non-finite input.
  auto bad = simulate(rng, 500, 0.5, soft, offset, 0.002);
  bad[17](1) = NAN;
  fit = fitEllipsoid(bad, magnetometerFitOptions());
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.error.find("finite"), std::string::npos) << fit.error;
}

TEST(MagCalibrationSimulated, MinMaxFindsTheHardIronOfASphere) {
  std::mt19937 rng(9);
  const Eigen::Vector3d offset(0.3, -0.2, 0.1);
  const auto raw = simulate(rng, 5000, 0.5, Eigen::Vector3d(1.1, 0.9, 1.0).asDiagonal(), offset, 0.001);
  const EllipsoidFit fit = fitHardIronMinMax(raw);
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_LT((fit.offset - offset).norm(), 0.01);
  EXPECT_NEAR(fit.matrix(0, 0) / fit.matrix(1, 1), 0.9 / 1.1, 0.01);
  EXPECT_LT(fit.magnitude_spread_pct, 1.5);
}

TEST(AngleSweep, UnwrapsAndMeasuresReversals) {
  std::vector<double> a;
  for (int i = 0; i <= 720; ++i) a.push_back(std::remainder(-i * M_PI / 180.0, 2 * M_PI));  // two turns clockwise
  a.insert(a.begin() + 100, a[95]);  // a 5 deg reversal
  const AngleSweep s = analyzeAngleSweep(a);
  EXPECT_NEAR(s.net_sweep_rad, -4 * M_PI, 1e-9);
  EXPECT_NEAR(s.max_reversal_rad, 4 * M_PI / 180.0, 1e-9);
  EXPECT_TRUE(s.coversMonotonically(2 * M_PI, 5 * M_PI / 180));
  EXPECT_FALSE(s.coversMonotonically(2 * M_PI, 3 * M_PI / 180));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
