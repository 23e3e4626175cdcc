// Behaviour of every portable orientation filter on synthetic data: convergence from a
// wrong start, holding still, following a constant-rate rotation, float vs double, and
// robustness against bad input. Typed over filter x scalar.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "imu_fusion/orientation/complementary.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/kalman_angle.h"
#include "imu_fusion/orientation/madgwick.h"
#include "imu_fusion/orientation/mahony.h"

using namespace imu_fusion::orientation;

namespace {

constexpr double kG = 9.81;
const Vec3<double> kFieldEnu(0.0, 20.0, -40.0);  // uT, northern hemisphere

struct Sample {
  Vec3<double> gyr, acc, mag;
  Quat<double> truth;
};

// Noise-free or noisy readings of a sensor at orientation q turning at body rate w.
Sample reading(const Quat<double>& q, const Vec3<double>& w, std::mt19937* rng = nullptr) {
  Sample s;
  s.truth = q;
  s.gyr = w;
  s.acc = q.rotateInverse(Vec3<double>(0, 0, kG));
  s.mag = q.rotateInverse(kFieldEnu);
  if (rng != nullptr) {
    std::normal_distribution<double> ng(0.0, 0.005), na(0.0, 0.05), nm(0.0, 0.3);
    s.gyr += Vec3<double>(ng(*rng), ng(*rng), ng(*rng));
    s.acc += Vec3<double>(na(*rng), na(*rng), na(*rng));
    s.mag += Vec3<double>(nm(*rng), nm(*rng), nm(*rng));
  }
  return s;
}

double angleBetween(const Quat<double>& a, const Quat<double>& b) {
  return rotationAngle((a * b.conjugate()).normalized());
}

template <class F>
void feed(F& f, const Sample& s, double dt, bool use_mag) {
  using S = typename F::Scalar;
  const S g[3] = {S(s.gyr.x), S(s.gyr.y), S(s.gyr.z)};
  const S a[3] = {S(s.acc.x), S(s.acc.y), S(s.acc.z)};
  const S m[3] = {S(s.mag.x), S(s.mag.y), S(s.mag.z)};
  if (use_mag) f.update(g, a, m, S(dt));
  else f.update(g, a, S(dt));
}

template <class F>
Quat<double> estimate(const F& f) {
  const auto q = f.quaternion();
  return Quat<double>(q.w, q.x, q.y, q.z).normalized();
}

template <class F>
struct FilterTest : public ::testing::Test {};

using Filters = ::testing::Types<Mahony<double>, Mahony<float>, Madgwick<double>, Madgwick<float>,
                                 Complementary<double>, Complementary<float>, KalmanAngle<double>,
                                 KalmanAngle<float>, Decoupled<double>, Decoupled<float>>;
TYPED_TEST_SUITE(FilterTest, Filters);

const double kDeg = 3.14159265358979323846 / 180.0;

TYPED_TEST(FilterTest, ConvergesFromWrongStart) {
  TypeParam f;
  Euler<double> wrong;
  wrong.roll_rad = 40 * kDeg;
  wrong.pitch_rad = -25 * kDeg;
  wrong.yaw_rad = 70 * kDeg;
  // The first sample (which the filters align to) is from a different orientation.
  feed(f, reading(quatFromEuler(wrong), Vec3<double>()), 0.01, true);
  const Quat<double> level;  // truth from now on: level, x east
  ASSERT_GT(angleBetween(estimate(f), level), 30 * kDeg);
  std::mt19937 rng(1);
  for (int i = 0; i < 200 * 100; ++i) feed(f, reading(level, Vec3<double>(), &rng), 0.01, true);
  EXPECT_LT(angleBetween(estimate(f), level), 2 * kDeg);
}

TYPED_TEST(FilterTest, HoldsStillDataStill) {
  TypeParam f;
  Euler<double> e;
  e.roll_rad = 10 * kDeg;
  e.pitch_rad = 5 * kDeg;
  e.yaw_rad = -30 * kDeg;
  const Quat<double> q = quatFromEuler(e);
  std::mt19937 rng(2);
  double worst = 0;
  for (int i = 0; i < 120 * 100; ++i) {
    feed(f, reading(q, Vec3<double>(), &rng), 0.01, true);
    // The first seconds carry the noise of the sample the filter aligned to (heading
    // time constants are 10-50 s); then the estimate must stay put.
    if (i > 100 * 100) worst = std::max(worst, angleBetween(estimate(f), q));
  }
  EXPECT_LT(worst, 1.0 * kDeg);
}

TYPED_TEST(FilterTest, FollowsConstantRateRotation) {
  TypeParam f;
  const double rate = 0.5;  // rad/s about the vertical
  const double dt = 0.01;
  std::mt19937 rng(3);
  double worst = 0;
  for (int i = 0; i < 30 * 100; ++i) {
    const Quat<double> q = Quat<double>::aboutZ(rate * i * dt);
    feed(f, reading(q, Vec3<double>(0, 0, rate), &rng), dt, true);
    if (i > 100) worst = std::max(worst, angleBetween(estimate(f), Quat<double>::aboutZ(rate * i * dt)));
  }
  EXPECT_LT(worst, 3 * kDeg);
  // And a tumble about a horizontal axis (6D tilt only for the Euler filters' sake:
  // compare inclination, i.e. the up axis).
  TypeParam g;
  for (int i = 0; i < 20 * 100; ++i) {
    const Quat<double> q = Quat<double>::fromAxisAngle(Vec3<double>(1, 0, 0), 0.3 * i * dt);
    feed(g, reading(q, Vec3<double>(0.3, 0, 0)), dt, false);
    const Quat<double> est = estimate(g);
    const Vec3<double> up_est = est.rotateInverse(Vec3<double>(0, 0, 1));
    const Vec3<double> up_true = q.rotateInverse(Vec3<double>(0, 0, 1));
    ASSERT_LT(std::acos(std::min(1.0, up_est.dot(up_true))), 3 * kDeg) << "at t=" << i * dt;
  }
}

TYPED_TEST(FilterTest, SurvivesBadInput) {
  TypeParam f;
  using S = typename TypeParam::Scalar;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const S good_g[3] = {S(0.1), S(-0.2), S(0.3)};
  const S good_a[3] = {S(0), S(0), S(kG)};
  const S good_m[3] = {S(0), S(20), S(-40)};
  const S bad[][3] = {{nan, 0, 0}, {0, inf, 0}, {0, 0, -inf}, {0, 0, 0}, {S(1e30), S(1e30), S(1e30)}};
  const S dts[] = {S(-1), S(0), nan, inf, S(1e6), S(1e-12), S(0.01)};
  auto check = [&](const char* what) {
    const auto q = f.quaternion();
    ASSERT_TRUE(std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) << what;
    ASSERT_NEAR(q.norm(), 1.0, 1e-3) << what;
    ASSERT_TRUE(std::isfinite(f.tiltStd()) && std::isfinite(f.headingStd())) << what;
  };
  // Before any valid sample.
  for (const auto& b : bad) {
    f.update(b, b, b, S(0.01));
    f.updateMag(b);
    check("uninitialised");
  }
  f.update(good_g, good_a, good_m, S(0.01));
  for (int rep = 0; rep < 3; ++rep) {
    for (const auto& b : bad) {
      for (S dt : dts) {
        f.update(b, good_a, good_m, dt);
        check("bad gyro");
        f.update(good_g, b, good_m, dt);
        check("bad acc");
        f.update(good_g, good_a, b, dt);
        check("bad mag");
        f.updateMag(b);
        check("bad async mag");
        f.update(good_g, good_a, dt);
        check("bad dt");
      }
    }
  }
  // Still converges afterwards.
  const S zero_g[3] = {S(0), S(0), S(0)};
  for (int i = 0; i < 200 * 100; ++i) f.update(zero_g, good_a, good_m, S(0.01));
  const auto q = f.quaternion();
  EXPECT_LT(rotationAngle(Quat<double>(q.w, q.x, q.y, q.z)), 3 * kDeg);
}

// float follows double: same data, the float filter's orientation stays within 1e-4 rad
// of the double filter's and a second float run is bit-identical (deterministic).
template <class FD, class FF>
void floatMatchesDouble() {
  FD fd;
  FF ff1, ff2;
  std::mt19937 rng(4);
  double worst = 0;
  const double dt = 0.01;
  // A consistent tumbling motion: the truth integrates the body rate.
  Quat<double> truth = quatFromEuler(Euler<double>{0.2, -0.1, 0.5});
  for (int i = 0; i < 10 * 100; ++i) {
    const double t = i * dt;
    const Vec3<double> w(0.4 * std::sin(t), 0.3 * std::cos(0.7 * t), 0.5);
    truth = (truth * Quat<double>::fromRotationVector(w * dt)).normalized();
    Sample s = reading(truth, w, &rng);
    feed(fd, s, dt, true);
    feed(ff1, s, dt, true);
    feed(ff2, s, dt, true);
    worst = std::max(worst, angleBetween(estimate(fd), estimate(ff1)));
    const auto a = ff1.quaternion(), b = ff2.quaternion();
    ASSERT_TRUE(a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z);
  }
  EXPECT_LT(worst, 1e-4);
}

TEST(FloatVsDouble, Mahony) { floatMatchesDouble<Mahony<double>, Mahony<float>>(); }
TEST(FloatVsDouble, Madgwick) { floatMatchesDouble<Madgwick<double>, Madgwick<float>>(); }
TEST(FloatVsDouble, Complementary) { floatMatchesDouble<Complementary<double>, Complementary<float>>(); }
TEST(FloatVsDouble, Kalman) { floatMatchesDouble<KalmanAngle<double>, KalmanAngle<float>>(); }
TEST(FloatVsDouble, Decoupled) { floatMatchesDouble<Decoupled<double>, Decoupled<float>>(); }

}  // namespace
