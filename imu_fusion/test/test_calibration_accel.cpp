// Accelerometer calibration: six-position (thesis 3.35/3.36), ellipsoid from still
// poses, still-period detection, and the running gain correction (3.37).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "imu_fusion/calibration/accelerometer_calibration.h"
#include "imu_fusion/calibration/running_accel_gain_correction.h"
#include "imu_fusion/calibration/still_detection.h"

using namespace imu_fusion::calibration;

namespace {

constexpr double kG = 9.81;

// A sensor with offset, per-axis gain and cross-axis coupling: raw = distortion * a + offset.
struct Sensor {
  Eigen::Matrix3d distortion;
  Eigen::Vector3d offset;
  Eigen::Vector3d read(const Eigen::Vector3d& a) const { return distortion * a + offset; }
};

// A recording: still poses (each `still_s` long, up = the given direction in the sensor
// frame) joined by 1 s of motion, 100 Hz, noise.
void record(const Sensor& s, const std::vector<Eigen::Vector3d>& ups, double noise, std::mt19937& rng,
            std::vector<double>& t, std::vector<Eigen::Vector3d>& v, double still_s = 3.0) {
  std::normal_distribution<double> g(0, 1);
  double now = 0;
  for (std::size_t k = 0; k < ups.size(); ++k) {
    const Eigen::Vector3d up = kG * ups[k].normalized();
    for (int i = 0; i < static_cast<int>(still_s * 100); ++i, now += 0.01) {
      t.push_back(now);
      v.push_back(s.read(up) + noise * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    if (k + 1 == ups.size()) break;
    const Eigen::Vector3d next = kG * ups[k + 1].normalized();
    for (int i = 0; i < 100; ++i, now += 0.01) {  // moving: swinging between poses
      const double f = i / 100.0;
      const Eigen::Vector3d a = (1 - f) * up + f * next + 3.0 * std::sin(f * 20) * Eigen::Vector3d(1, -1, 0.5);
      t.push_back(now);
      v.push_back(s.read(a) + noise * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
  }
}

std::vector<Eigen::Vector3d> sixPoses() {
  return {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
}

std::vector<Eigen::Vector3d> randomPoses(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Vector3d> ups;
  for (int i = 0; i < n; ++i) ups.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
  return ups;
}

}  // namespace

TEST(StillDetection, FindsThePosesAndNotTheMotion) {
  std::mt19937 rng(1);
  Sensor s{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  record(s, sixPoses(), 0.02, rng, t, v);
  const auto segments = findStillSegments(t, v);
  ASSERT_EQ(segments.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_LT((segments[k].mean - kG * sixPoses()[k]).norm(), 0.01) << k;
    EXPECT_GT(segments[k].t_end_s - segments[k].t_begin_s, 2.0) << k;
  }
}

TEST(AccelSixPosition, RecoversOffsetAndGainFromARecording) {
  std::mt19937 rng(2);
  Sensor s{Eigen::Vector3d(1.04, 0.97, 1.02).asDiagonal(), Eigen::Vector3d(0.25, -0.4, 0.6)};
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  record(s, sixPoses(), 0.03, rng, t, v);
  const auto c = calibrateAccelSixPosition(posesFromSegments(findStillSegments(t, v)), kG);
  ASSERT_TRUE(c.ok) << c.error;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(c.offset(i), s.offset(i), 0.005) << i;
    EXPECT_NEAR(c.gain(i), 1.0 / s.distortion(i, i), 0.001) << i;
  }
  EXPECT_LT(c.max_gravity_error_pct, 0.1);
  EXPECT_GT(c.raw_magnitude_spread_pct, 1.0);
}

TEST(AccelSixPosition, MissingSideIsAnError) {
  std::vector<AccelPose> poses;
  for (const auto& up : sixPoses()) poses.push_back({kG * up, 100});
  poses[3] = poses[2];  // +x twice, -x never
  const auto c = calibrateAccelSixPosition(poses, kG);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("-x"), std::string::npos) << c.error;
  EXPECT_FALSE(calibrateAccelSixPosition({poses.begin(), poses.begin() + 3}, kG).ok);  // too few poses
}

TEST(AccelEllipsoid, RecoversOffsetGainAndMisalignmentFromRandomPoses) {
  std::mt19937 rng(4);
  Eigen::Matrix3d d;
  d << 1.03, 0.015, -0.01,
       0.015, 0.98, 0.02,
      -0.01, 0.02, 1.01;
  Sensor s{d, Eigen::Vector3d(-0.3, 0.2, 0.45)};
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  record(s, randomPoses(rng, 20), 0.03, rng, t, v);
  const auto poses = posesFromSegments(findStillSegments(t, v));
  ASSERT_EQ(poses.size(), 20u);
  const auto c = calibrateAccelEllipsoid(poses, kG);
  ASSERT_TRUE(c.ok) << c.error;
  const Eigen::Matrix3d expected = d.inverse();
  EXPECT_LT((c.offset - s.offset).norm(), 0.01);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(c.matrix(i, j), expected(i, j), 0.003) << i << j;
  EXPECT_LT(c.max_gravity_error_pct, 0.1);
  EXPECT_TRUE(c.full_matrix);
}

TEST(AccelEllipsoid, DegeneratePosesAreRejected) {
  std::mt19937 rng(6);
  std::normal_distribution<double> g(0, 1);
  // Too few poses.
  std::vector<AccelPose> few;
  for (const auto& up : randomPoses(rng, 7)) few.push_back({kG * up, 100});
  auto c = calibrateAccelEllipsoid(few, kG);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("too few"), std::string::npos) << c.error;
  // The board never moved: twelve "poses" of the same orientation.
  std::vector<AccelPose> same;
  for (int i = 0; i < 12; ++i) same.push_back({Eigen::Vector3d(0.1, 0.2, kG) + 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)), 100});
  c = calibrateAccelEllipsoid(same, kG);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("barely moved"), std::string::npos) << c.error;
  // Turned about z only (always level, x/y in the plane): a plane of poses.
  std::vector<AccelPose> planar;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    planar.push_back({kG * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0) + 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng)), 100});
  }
  c = calibrateAccelEllipsoid(planar, kG);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("plane"), std::string::npos) << c.error;
}

TEST(AccelEllipsoid, AxisAlignedModelMatchesSixPositionOnSixPoses) {
  Sensor s{Eigen::Vector3d(1.05, 0.95, 1.0).asDiagonal(), Eigen::Vector3d(0.1, 0.2, -0.3)};
  std::vector<AccelPose> poses;
  for (const auto& up : sixPoses()) poses.push_back({s.read(kG * up), 100});
  const auto six = calibrateAccelSixPosition(poses, kG);
  const auto ell = calibrateAccelEllipsoid(poses, kG, EllipsoidModel::kAxisAligned);
  ASSERT_TRUE(six.ok) << six.error;
  ASSERT_TRUE(ell.ok) << ell.error;
  EXPECT_LT((six.offset - ell.offset).norm(), 1e-6);
  EXPECT_LT((six.gain - ell.gain).norm(), 1e-6);
}

TEST(RunningAccelGainCorrection, LearnsTheGainFromRestAndIgnoresMotion) {
  RunningAccelGainCorrection<float> corr;
  std::mt19937 rng(8);
  std::normal_distribution<float> g(0.f, 1.f);
  EXPECT_FLOAT_EQ(corr.factor(), 1.f);
  const float true_gain = 1.03f;  // the accelerometer reads 3 % high
  for (int i = 0; i < 3000; ++i) {
    // Rest samples in random tilts, and bursts of motion with gyro rate that must not count.
    const bool moving = (i / 100) % 3 == 2;
    Eigen::Vector3f up = Eigen::Vector3f(0.1f * g(rng), 0.1f * g(rng), 1.f).normalized() * 9.81f * true_gain;
    const Eigen::Vector3f a = moving ? Eigen::Vector3f(up + Eigen::Vector3f(4.f, -3.f, 2.f)) : up;
    const float w = moving ? 1.5f : 0.01f * g(rng);
    corr.update(a.x() + 0.02f * g(rng), a.y() + 0.02f * g(rng), a.z() + 0.02f * g(rng), w, 0.f, 0.f);
  }
  EXPECT_TRUE(corr.converged());
  EXPECT_NEAR(corr.factor(), 1.f / true_gain, 0.002f);
  EXPECT_NEAR(corr.gainCorrection(), true_gain, 0.002f);
  corr.reset();
  EXPECT_FLOAT_EQ(corr.factor(), 1.f);
  EXPECT_FALSE(corr.update(NAN, 0.f, 9.81f));
}

TEST(RunningAccelGainCorrection, CorrectionIsClamped) {
  RunningAccelGainCorrection<double>::Config cfg;
  cfg.rest_tolerance = 0.5;
  cfg.max_correction = 0.05;
  cfg.min_samples = 10;
  RunningAccelGainCorrection<double> corr(cfg);
  for (int i = 0; i < 100; ++i) corr.update(0.0, 0.0, 9.80665 * 1.3);
  EXPECT_NEAR(corr.factor(), 0.95, 1e-12);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
