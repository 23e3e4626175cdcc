// Forward (linear) acceleration removal of the shared AccelPreprocessor: dv/dt from
// successive measured forward speeds, matched with the accelerometer over the same GPS
// interval (forward_accel_compensation). A level sensor accelerating along x at 3 m/s^2
// sees a specific force tilted by atan(3/9.81) = 17 deg; with 1 Hz (and 10 Hz) speeds the
// filters must stay nearly level, without the compensation they must not (so the test
// fails if it does nothing), and a wrong start must still converge (the x axis then
// reports the estimate's interval-mean error, 0.5-1.5 s old). Bad speeds (NaN, Inf,
// jumps, duplicates, huge gaps) never make anything NaN nor exceed the documented bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "driven_preprocessor.h"
#include "imu_fusion/orientation/accel_preprocessor.h"
#include "imu_fusion/orientation/orientation_filter.h"

using namespace imu_fusion::orientation;

namespace {

constexpr double kG = 9.81;
constexpr double kRad2Deg = 180.0 / M_PI;
const double kFieldEnu[3] = {0.0, 20.0, -40.0};  // uT, northern hemisphere

struct RunResult {
  double max_pitch_err_deg = 0;  // over the whole run
  double rms_pitch_err_deg = 0;  // from the start of the acceleration on
  double final_pitch_err_deg = 0;
  double rest_end_pitch_err_deg = 0;  // at the end of the rest, before the acceleration
  bool finite = true;
};

// Level at identity (body x east), at rest for rest_s, then accelerating along body x at accel_mps2 for accel_s,
// then cruising for cruise_s. IMU at 100 Hz with magnetometer, speed every speed_period_s
// (exact, from the true motion) when use_speed.
RunResult run(const std::string& filter, double compensation, bool use_speed, double speed_period_s = 1.0,
              double accel_mps2 = 3.0, double rest_s = 5.0, double accel_s = 10.0, double cruise_s = 10.0,
              double initial_pitch_rad = 0.0) {
  auto f = makeOrientationFilter(filter);
  EXPECT_TRUE(f != nullptr) << filter;
  EXPECT_TRUE(f->setParam("forward_accel_compensation", compensation));
  // The decoupled filter's tilt hold ignores the accelerometer while the gyro shows no
  // tilting at all, which a noise-free synthetic gyro always does: off here, so the test
  // sees what the accelerometer would do (a real gyro's noise and the aircraft's motion
  // release the hold; the virtual flight shows the effect with the hold on).
  f->setParam("tilt_hold_rate_rad_s", 0.0);
  const double dt = 0.01;
  const double total_s = rest_s + accel_s + cruise_s;
  const int n = static_cast<int>(std::lround(total_s / dt));
  const int speed_every = static_cast<int>(std::lround(speed_period_s / dt));
  RunResult r;
  double sum2 = 0;
  int count = 0;
  for (int i = 0; i <= n; ++i) {
    const double t = i * dt;
    const double ta = std::min(std::max(t - rest_s, 0.0), accel_s);
    const bool accelerating = t > rest_s && t <= rest_s + accel_s;
    const double speed = accel_mps2 * ta;
    if (use_speed && i % speed_every == 0) f->setForwardSpeed(speed);
    const double gyr[3] = {0, 0, 0};
    double acc[3] = {accelerating ? accel_mps2 : 0.0, 0.0, kG};
    if (i == 0) {
      // The filters align from the first sample: a tilted first reading starts them wrong.
      acc[0] = -kG * std::sin(initial_pitch_rad);
      acc[2] = kG * std::cos(initial_pitch_rad);
    }
    f->update(gyr, acc, kFieldEnu, dt);
    const Quat<double> q = f->quaternion();
    if (!q.isFinite()) r.finite = false;
    const double pitch_err = std::fabs(eulerFromQuat(q).pitch_rad) * kRad2Deg;
    if (t > 0.5) r.max_pitch_err_deg = std::max(r.max_pitch_err_deg, pitch_err);
    r.final_pitch_err_deg = pitch_err;
    if (i == static_cast<int>(std::lround(rest_s / dt))) r.rest_end_pitch_err_deg = pitch_err;
    if (t > rest_s) {
      sum2 += pitch_err * pitch_err;
      ++count;
    }
  }
  r.rms_pitch_err_deg = std::sqrt(sum2 / std::max(count, 1));
  return r;
}

}  // namespace

// The filters that use the shared preprocessor (madgwick, complementary and kalman take
// no speed).
class ForwardAccel : public ::testing::TestWithParam<const char*> {};

TEST_P(ForwardAccel, TakeOffRunStaysLevelWithOneHzSpeed) {
  const RunResult with = run(GetParam(), 1, true);
  const RunResult without = run(GetParam(), 0, true);
  const RunResult no_speed = run(GetParam(), 1, false);
  std::printf("%s, 3 m/s^2 for 10 s, 1 Hz speed: max |pitch error| with %.2f deg, without %.2f deg, "
              "no speed %.2f deg; RMS %.2f / %.2f / %.2f deg\n",
              GetParam(), with.max_pitch_err_deg, without.max_pitch_err_deg, no_speed.max_pitch_err_deg,
              with.rms_pitch_err_deg, without.rms_pitch_err_deg, no_speed.rms_pitch_err_deg);
  EXPECT_TRUE(with.finite && without.finite && no_speed.finite);
  // Without the compensation the 17 deg apparent tilt pulls the estimate far off.
  EXPECT_GT(without.max_pitch_err_deg, 5.0);
  // The switch off equals no speed at all for the tilt (the centripetal term is 0 here).
  EXPECT_NEAR(without.max_pitch_err_deg, no_speed.max_pitch_err_deg, 1e-9);
  // With it the sensor stays level through the onset and the end of the acceleration
  // too (a plain held difference, 1 s late, left 4.9 deg for decoupled with
  // tau_acc_damping 0.5, 1.6 for Mahony).
  EXPECT_LT(with.max_pitch_err_deg, 0.05 * without.max_pitch_err_deg);
  EXPECT_LT(with.max_pitch_err_deg, 0.5);
  EXPECT_LT(with.rms_pitch_err_deg, 0.05 * without.rms_pitch_err_deg);
}

TEST_P(ForwardAccel, TenHzSpeedAlsoWorks) {
  const RunResult with = run(GetParam(), 1, true, 0.1);
  const RunResult without = run(GetParam(), 0, true, 0.1);
  std::printf("%s, 10 Hz speed: max |pitch error| with %.2f deg, without %.2f deg; RMS %.2f / %.2f deg\n",
              GetParam(), with.max_pitch_err_deg, without.max_pitch_err_deg, with.rms_pitch_err_deg,
              without.rms_pitch_err_deg);
  EXPECT_GT(without.max_pitch_err_deg, 5.0);
  EXPECT_LT(with.max_pitch_err_deg, 0.05 * without.max_pitch_err_deg);
  EXPECT_LT(with.rms_pitch_err_deg, 0.05 * without.rms_pitch_err_deg);
}

// Started 20 deg off in pitch, at rest with 1 Hz speeds (0) for 20 s and then the same
// take-off run: the delayed, once-per-interval pitch observation still converges, about
// as fast as the raw accelerometer does at rest without a speed.
TEST_P(ForwardAccel, WrongStartConvergesWithSpeed) {
  const double start = 20.0 * M_PI / 180.0;
  const RunResult with = run(GetParam(), 1, true, 1.0, 3.0, 20.0, 10.0, 20.0, start);
  const RunResult no_speed = run(GetParam(), 1, false, 1.0, 0.0, 20.0, 10.0, 20.0, start);
  std::printf("%s, 20 deg wrong start: pitch error after 20 s %.3f deg (no speed %.3f deg), at the end %.3f deg; "
              "RMS during and after the acceleration %.3f deg\n",
              GetParam(), with.rest_end_pitch_err_deg, no_speed.rest_end_pitch_err_deg, with.final_pitch_err_deg,
              with.rms_pitch_err_deg);
  EXPECT_TRUE(with.finite);
  EXPECT_LT(with.rest_end_pitch_err_deg, 2.0 * no_speed.rest_end_pitch_err_deg + 0.5);
  EXPECT_LT(with.final_pitch_err_deg, 0.5);
  EXPECT_LT(with.rms_pitch_err_deg, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Filters, ForwardAccel, ::testing::Values("decoupled", "mahony"));

// The preprocessor alone: what it removes from a known specific force.
template <typename S>
class ForwardAccelPre : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ForwardAccelPre, Scalars);

TYPED_TEST(ForwardAccelPre, DifferenceHoldAndExpiry) {
  using S = TypeParam;
  DrivenPreprocessor<S> pre;
  AccelParams<S> p;
  p.lever_arm_x_m = p.lever_arm_y_m = p.lever_arm_z_m = S(0);
  const Vec3<S> gyr(0, 0, 0), up(0, 0, 1), acc(S(3), S(0), S(kG));
  S trust;
  const S dt = S(0.01);
  auto step = [&](int samples) {
    Vec3<S> out;
    for (int i = 0; i < samples; ++i) out = pre.apply(p, gyr, acc, up, dt, &trust);
    return out;
  };
  // A first, lone speed: no difference yet, nothing removed.
  pre.setForwardSpeed(S(10));
  EXPECT_NEAR(step(100).x, 3.0, 1e-5);
  // 1 s later 3 m/s faster: 3 m/s^2, all of the x axis' excess over the interval, removed
  // and held until the next speed.
  pre.setForwardSpeed(S(13));
  EXPECT_NEAR(step(1).x, 0.0, 1e-3);
  EXPECT_NEAR(pre.forwardAccel(), 3.0, 1e-3);
  step(9);
  // A speed 0.1 s later keeps the reference and the estimate (no 0.1 s difference).
  pre.setForwardSpeed(S(13.2));
  EXPECT_NEAR(step(1).x, 0.0, 1e-3);
  // The speed expires after speed_timeout_s (2 s): nothing removed any more.
  EXPECT_NEAR(step(250).x, 3.0, 1e-5);
  // After the expiry a new speed is lone again (no difference over the 3.6 s gap).
  pre.setForwardSpeed(S(30));
  EXPECT_NEAR(step(1).x, 3.0, 1e-5);
  // Switched off: nothing removed although an estimate exists.
  step(99);
  // The GPS says 1 m/s^2 while the x axis read 3 more than the estimate's gravity over
  // the interval: the 2 m/s^2 left is what the filter sees (as a pitch error).
  pre.setForwardSpeed(S(31));
  EXPECT_NEAR(step(1).x, 2.0, 1e-3);
  p.forward_accel_compensation = false;
  EXPECT_NEAR(step(1).x, 3.0, 1e-5);
}

TYPED_TEST(ForwardAccelPre, GapLongerThanTypicalIsIgnored) {
  using S = TypeParam;
  DrivenPreprocessor<S> pre;
  AccelParams<S> p;
  p.lever_arm_x_m = p.lever_arm_y_m = p.lever_arm_z_m = S(0);
  p.speed_timeout_s = S(5);
  const Vec3<S> gyr(0, 0, 0), up(0, 0, 1), acc(S(0), S(0), S(kG));
  S trust;
  auto step = [&](int samples) {
    for (int i = 0; i < samples; ++i) pre.apply(p, gyr, acc, up, S(0.01), &trust);
  };
  // 2 Hz speeds, +1 m/s^2.
  for (int k = 0; k < 6; ++k) {
    pre.setForwardSpeed(S(0.5 * k));
    step(50);
  }
  EXPECT_NEAR(pre.forwardAccel(), 1.0, 1e-3);
  // A 3 s gap (6 typical intervals, within the 5 s timeout): dropped, not a 3 s mean.
  step(250);
  pre.setForwardSpeed(S(20));
  step(1);
  EXPECT_EQ(pre.forwardAccel(), S(0));
  // The next regular interval gives an estimate again.
  step(49);
  pre.setForwardSpeed(S(20.5));
  step(1);
  EXPECT_NEAR(pre.forwardAccel(), 1.0, 1e-3);
}

TYPED_TEST(ForwardAccelPre, BadSpeedsNeverNaNAndBounded) {
  using S = TypeParam;
  DrivenPreprocessor<S> pre;
  AccelParams<S> p;
  const Vec3<S> gyr(S(0.1), S(-0.2), S(0.3)), up(0, 0, 1), acc(S(0.5), S(0.2), S(kG));
  S trust;
  const S bound = S(AccelPreprocessor<S>::kMaxForwardAccelG) * p.gravity_mps2;
  const S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
  const S big = std::numeric_limits<S>::max();
  const S bad[] = {S(20), nan, S(21), inf, -inf, S(1e6), S(22), big, -big, S(-1e30), S(0), S(23), S(1e-30)};
  const S dts[] = {S(0.01), S(0), S(-0.5), nan, S(1e6), S(0.01)};
  int k = 0;
  for (int round = 0; round < 20; ++round) {
    for (S v : bad) {
      pre.setForwardSpeed(v);
      for (int i = 0; i < 60; ++i) {
        const S dt = dts[(k++) % 6];
        const Vec3<S> out = pre.apply(p, gyr, acc, up, dt, &trust);
        ASSERT_TRUE(out.isFinite());
        ASSERT_TRUE(std::isfinite(pre.forwardAccel()));
        ASSERT_LE(std::fabs(pre.forwardAccel()), bound);
      }
    }
  }
  // A glitch (a jump of 1000 m/s) is dropped, not clamped to the bound, and the next
  // regular difference (from the glitch as reference, implausible again) is dropped too.
  pre.reset();
  auto steps = [&](int samples) {
    for (int i = 0; i < samples; ++i) pre.apply(p, gyr, acc, up, S(0.01), &trust);
  };
  pre.setForwardSpeed(S(20));
  steps(100);
  pre.setForwardSpeed(S(1020));
  steps(100);
  EXPECT_EQ(pre.forwardAccel(), S(0));
  pre.setForwardSpeed(S(21));
  steps(100);
  EXPECT_EQ(pre.forwardAccel(), S(0));
  pre.setForwardSpeed(S(22));
  steps(1);
  EXPECT_NEAR(pre.forwardAccel(), 1.0, 1e-3);
}

// Without any speed (BROAD, a hand-held sensor) the preprocessor's output is unchanged by
// the switch: bit-identical specific force.
TEST(ForwardAccelNoSpeed, SwitchChangesNothing) {
  DrivenPreprocessor<double> a, b;
  AccelParams<double> pa, pb;
  pb.forward_accel_compensation = false;
  double ta, tb;
  for (int i = 0; i < 1000; ++i) {
    const Vec3<double> gyr(std::sin(i * 0.01), std::cos(i * 0.013), 0.2), acc(1.0 + 0.1 * i, -0.5, kG);
    const Vec3<double> oa = a.apply(pa, gyr, acc, Vec3<double>(0, 0, 1), 0.01, &ta);
    const Vec3<double> ob = b.apply(pb, gyr, acc, Vec3<double>(0, 0, 1), 0.01, &tb);
    ASSERT_EQ(oa.x, ob.x);
    ASSERT_EQ(oa.y, ob.y);
    ASSERT_EQ(oa.z, ob.z);
    ASSERT_EQ(ta, tb);
  }
}
