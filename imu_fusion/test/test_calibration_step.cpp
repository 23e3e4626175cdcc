// Step-response figures on a synthetic second-order response with known overshoot, and
// the Mahony replay of the thesis's 92 deg step.
#include <gtest/gtest.h>

#include <cmath>

#include "imu_fusion/calibration/filter_step_replay.h"
#include "imu_fusion/calibration/step_response.h"

using namespace imu_fusion::calibration;

namespace {
// Unit-step response of wn^2 / (s^2 + 2 zeta wn s + wn^2), scaled from y0 to y1.
std::vector<double> secondOrder(const std::vector<double>& t, double zeta, double wn, double y0, double y1) {
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  std::vector<double> y;
  for (double s : t) {
    const double u = 1 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s));
    y.push_back(y0 + (y1 - y0) * u);
  }
  return y;
}
}  // namespace

TEST(StepMetrics, SecondOrderResponseWithKnownOvershoot) {
  const double zeta = 0.4, wn = 3.0;
  std::vector<double> t;
  for (int i = 0; i <= 20000; ++i) t.push_back(i * 0.001);  // 20 s at 1 kHz
  const auto y = secondOrder(t, zeta, wn, 0.0, 92.0);
  const StepMetrics m = computeStepMetrics(t, y);
  ASSERT_TRUE(m.ok) << m.error;
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  const double overshoot = 100 * std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta));  // 25.38 %
  EXPECT_NEAR(m.overshoot_pct, overshoot, 0.05);
  EXPECT_NEAR(m.peak_time_s, M_PI / wd, 0.002);
  EXPECT_NEAR(m.final, 92.0, 0.01);
  // 10-90 % rise time, from the analytic response solved numerically (fine grid).
  double t10 = -1, t90 = -1;
  for (double s = 0; s < 3; s += 1e-6) {
    const double u = 1 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s));
    if (t10 < 0 && u >= 0.1) t10 = s;
    if (t90 < 0 && u >= 0.9) { t90 = s; break; }
  }
  EXPECT_NEAR(m.rise_time_s, t90 - t10, 0.002);
  // 2 % settling: the envelope bound 4/(zeta wn) is an upper estimate; the exact one is
  // the last time |u - 1| exceeds 0.02, found on the same grid.
  double last_out = 0;
  for (double s = 0; s < 20; s += 1e-5) {
    const double u = 1 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s));
    if (std::fabs(u - 1) > 0.02) last_out = s;
  }
  EXPECT_NEAR(m.settling_time_s, last_out, 0.002);
  EXPECT_LT(m.settling_time_s, 4 / (zeta * wn));
  EXPECT_TRUE(m.settled);
}

TEST(StepMetrics, FallingStepAndBadInput) {
  std::vector<double> t;
  for (int i = 0; i <= 5000; ++i) t.push_back(i * 0.002);
  const auto y = secondOrder(t, 0.7, 4.0, 92.0, 0.0);  // 4.6 % overshoot, downwards
  const StepMetrics m = computeStepMetrics(t, y);
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_NEAR(m.overshoot_pct, 100 * std::exp(-0.7 * M_PI / std::sqrt(1 - 0.49)), 0.05);
  EXPECT_FALSE(computeStepMetrics(t, std::vector<double>(t.size(), 5.0)).ok);  // no step
  EXPECT_FALSE(computeStepMetrics({0, 1}, {0, 1}).ok);
  EXPECT_FALSE(computeStepMetrics({0, 1, 1}, {0, 1, 2}).ok);  // time not increasing
}

TEST(StepReplay, MahonyConvergesToTheThesisStepAndHigherKpIsFaster) {
  const auto board = simulateStillBoard(92.0, 0.0, 20.0, 100.0, 1);
  StepReplayOptions slow, fast;
  slow.kp = 1.0;
  slow.ki = 0.0;
  fast.kp = 5.0;
  fast.ki = 0.7;
  const StepReplay a = replayMahonyStep(board, slow), b = replayMahonyStep(board, fast);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(b.ok) << b.error;
  std::printf("[ figures  ] 92 deg step: Kp 1 Ki 0: rise %.2f s, overshoot %.1f %%, settling %.2f s; "
              "Kp 5 Ki 0.7: rise %.2f s, overshoot %.1f %%, settling %.2f s\n",
              a.metrics.rise_time_s, a.metrics.overshoot_pct, a.metrics.settling_time_s, b.metrics.rise_time_s,
              b.metrics.overshoot_pct, b.metrics.settling_time_s);
  EXPECT_EQ(a.angle, 0);  // roll
  EXPECT_NEAR(a.metrics.final, 92.0, 1.0);
  EXPECT_NEAR(a.metrics.initial, 0.0, 1e-9);
  EXPECT_TRUE(a.metrics.settled);
  EXPECT_LT(b.metrics.rise_time_s, a.metrics.rise_time_s);
  EXPECT_LT(b.metrics.settling_time_s, a.metrics.settling_time_s);
  StepReplayOptions bad;
  bad.kp = -1;
  EXPECT_FALSE(replayMahonyStep(board, bad).ok);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
