// Quaternion / Euler utilities (thesis 3.1, 3.8-3.10), the shared building blocks, and
// the runtime filter selection.
#include <gtest/gtest.h>

#include <cmath>

#include "imu_fusion/orientation/common.h"
#include "imu_fusion/orientation/mahony.h"
#include "imu_fusion/orientation/orientation_filter.h"
#include "imu_fusion/orientation/quaternion.h"

using namespace imu_fusion::orientation;

TEST(Quaternion, EulerRoundTripXyz) {
  for (double r = -3.0; r <= 3.0; r += 0.7)
    for (double p = -1.5; p <= 1.5; p += 0.5)
      for (double y = -3.0; y <= 3.0; y += 0.9) {
        Euler<double> e{r, p, y};
        const Euler<double> back = eulerFromQuat(quatFromEuler(e));
        EXPECT_NEAR(back.roll_rad, r, 1e-9);
        EXPECT_NEAR(back.pitch_rad, p, 1e-9);
        EXPECT_NEAR(back.yaw_rad, y, 1e-9);
      }
}

TEST(Quaternion, RotationConventionSensorToEarth) {
  // Yaw +90 deg: the sensor's x axis points north (+y in ENU).
  const Quat<double> q = quatFromEuler(Euler<double>{0, 0, M_PI / 2});
  const Vec3<double> x = q.rotate(Vec3<double>(1, 0, 0));
  EXPECT_NEAR(x.y, 1.0, 1e-12);
  // Roll 180: the sensor's z points down.
  const Quat<double> r = quatFromEuler(Euler<double>{M_PI, 0, 0});
  EXPECT_NEAR(r.rotate(Vec3<double>(0, 0, 1)).z, -1.0, 1e-12);
}

TEST(Quaternion, FastExpMatchesExact) {
  for (double a = 1e-6; a < 0.5; a *= 1.7) {
    const Vec3<double> v = Vec3<double>(0.3, -0.5, 0.8).normalized() * a;
    const Quat<double> e = Quat<double>::fromRotationVector(v), f = Quat<double>::fromRotationVectorFast(v);
    EXPECT_NEAR(e.w, f.w, 1e-10);
    EXPECT_NEAR(e.x, f.x, 1e-10);
  }
}

// halfAngleCosSin's shortest series (|angle/2| < 1e-4) must give the same bits as the
// longer Estrin series it replaces there (the terms it drops are below half an ulp), in
// double and in float, and both must match cos/sin.
template <typename S>
void checkHalfAngleShortSeries() {
  // Up to 0.05 rad: a threshold set too high would drop terms that change the bits there.
  for (double a = 1e-12; a < 0.05; a *= 1.3) {
    for (double sign : {1.0, -1.0}) {
      const S angle = S(sign * a);
      S c, s;
      halfAngleCosSin(angle, &c, &s);
      const S h = S(0.5) * angle, h2 = h * h, h4 = h2 * h2;
      const S c_long = (S(1) - h2 * S(0.5)) + h4 * (S(1) / 24 - h2 * (S(1) / 720));
      const S s_long = h * ((S(1) - h2 * (S(1) / 6)) + h4 * (S(1) / 120 - h2 * (S(1) / 5040)));
      EXPECT_EQ(c, c_long) << "angle " << a;
      EXPECT_EQ(s, s_long) << "angle " << a;
      EXPECT_NEAR(static_cast<double>(c), std::cos(0.5 * static_cast<double>(angle)), 1e-15 + 1e-7 * (sizeof(S) == 4));
      EXPECT_NEAR(static_cast<double>(s), std::sin(0.5 * static_cast<double>(angle)),
                  (sizeof(S) == 4 ? 1e-7 : 4e-16) * a);
    }
  }
}

TEST(Quaternion, HalfAngleShortSeriesSameBits) {
  checkHalfAngleShortSeries<double>();
  checkHalfAngleShortSeries<float>();
}

TEST(Quaternion, AccMagAlignment) {
  const Quat<double> truth = quatFromEuler(Euler<double>{0.4, -0.3, 2.0});
  const Vec3<double> acc = truth.rotateInverse(Vec3<double>(0, 0, 9.81));
  const Vec3<double> mag = truth.rotateInverse(Vec3<double>(0, 18, -42));
  Quat<double> q;
  ASSERT_TRUE(quatFromAccMag(acc, &mag, &q));
  EXPECT_LT(rotationAngle(q * truth.conjugate()), 1e-9);
  EXPECT_FALSE(quatFromAccMag(Vec3<double>(), &mag, &q));
  const Vec3<double> up_down(0, 0, -9.81);  // upside down: roll 180
  ASSERT_TRUE(quatFromAccMag(up_down, static_cast<const Vec3<double>*>(nullptr), &q));
  EXPECT_NEAR(std::fabs(eulerFromQuat(q).roll_rad), M_PI, 1e-6);
}

TEST(Common, LeverArmRemovesCentripetal) {
  AccelPreprocessor<double> pre;
  pre.reset();
  CommonParams<double> p;
  const Vec3<double> w(0, 0, 10);  // 10 rad/s about z
  const Vec3<double> r(p.lever_arm_x_m, p.lever_arm_y_m, p.lever_arm_z_m);
  const Vec3<double> g_body(0, 0, 9.81);
  const Vec3<double> measured = g_body + w.cross(w.cross(r));
  double trust;
  Vec3<double> out;
  for (int i = 0; i < 10; ++i) out = pre.apply(p, w, measured, Vec3<double>(0, 0, 1), 0.01, &trust);
  EXPECT_NEAR((out - g_body).norm(), 0.0, 1e-9);
}

// The angular acceleration term omegadot x r (low-passed as it stands, from successive
// omega x r): under a constant angular acceleration the output settles to the reference
// point's specific force, also after the lever arm changes (the estimate restarts).
TEST(Common, LeverArmRemovesAngularAcceleration) {
  AccelPreprocessor<double> pre;
  pre.reset();
  CommonParams<double> p;
  const Vec3<double> alpha(0.5, -1.0, 2.0);  // rad/s^2
  const Vec3<double> g_body(0, 0, 9.81);
  const double dt = 0.005;
  double trust;
  Vec3<double> out;
  for (int round = 0; round < 2; ++round) {
    const Vec3<double> r(p.lever_arm_x_m, p.lever_arm_y_m, p.lever_arm_z_m);
    for (int i = 0; i < 400; ++i) {  // 2 s, 100 time constants
      const Vec3<double> w = alpha * ((round * 400 + i) * dt);
      const Vec3<double> measured = g_body + alpha.cross(r) + w.cross(w.cross(r));
      out = pre.apply(p, w, measured, Vec3<double>(0, 0, 1), dt, &trust);
    }
    EXPECT_NEAR((out - g_body).norm(), 0.0, 1e-9) << "round " << round;
    p.lever_arm_x_m = -0.02;  // a new lever arm for the second round
    p.lever_arm_z_m = 0.01;
  }
}

// Nothing to remove (no lever arm, no speed, no turn heuristic): the input unchanged.
TEST(Common, PreprocessorWithoutFeaturesPassesThrough) {
  AccelPreprocessor<double> pre;
  pre.reset();
  CommonParams<double> p;
  p.lever_arm_x_m = p.lever_arm_y_m = p.lever_arm_z_m = 0;
  double trust = 0;
  const Vec3<double> acc(0.1, -0.2, 9.7);
  const Vec3<double> out = pre.apply(p, Vec3<double>(1, 2, 3), acc, Vec3<double>(0, 0, 1), 0.01, &trust);
  EXPECT_EQ(out.x, acc.x);
  EXPECT_EQ(out.y, acc.y);
  EXPECT_EQ(out.z, acc.z);
  EXPECT_EQ(trust, 1.0);
}

// The filters' entry point of the monitor (parameters known unchanged) gives what the
// checking one gives, also across a parameter change announced by paramsChanged().
TEST(Common, MagMonitorKnownParamsMatchesChecked) {
  MagFieldMonitor<double> a, b;
  a.reset();
  b.reset();
  MagRejectParams<double> p;
  for (int i = 0; i < 3000; ++i) {
    if (i == 1500) {
      p.mag_norm_threshold = 0.05;
      p.mag_ref_tau_s = 5;
      b.paramsChanged();
    }
    const double norm = 50 + (i > 1000 && i < 1200 ? 8.0 : 0.3 * std::sin(0.01 * i));
    const double sin_dip = -0.9 + 0.01 * std::cos(0.02 * i);
    const bool moving = (i / 100) % 2 == 0;
    const double fa = a.update(p, norm, sin_dip, 0.01, moving);
    const double fb = b.updateKnownParams(p, norm, sin_dip, 0.01, moving);
    ASSERT_EQ(fa, fb) << i;
    ASSERT_EQ(a.disturbed(), b.disturbed()) << i;
    ASSERT_EQ(a.referenceNorm(), b.referenceNorm()) << i;
  }
}

TEST(Common, CoordinatedTurnCompensation) {
  AccelPreprocessor<double> pre;
  pre.reset();
  CommonParams<double> p;
  p.lever_arm_x_m = p.lever_arm_y_m = p.lever_arm_z_m = 0;
  // Banked 30 deg turn at 20 m/s: omega = g tan(30)/v about earth up.
  // Positive roll (FLU) lowers the right wing: a right turn, negative yaw rate in ENU.
  const double bank = M_PI / 6, v = 20.0, rate = -9.81 * std::tan(bank) / v;
  const Quat<double> q = quatFromEuler(Euler<double>{bank, 0, 0});
  const Vec3<double> w_body = q.rotateInverse(Vec3<double>(0, 0, rate));
  // The accelerometer sees specific force straight down the body z axis (coordinated).
  const Vec3<double> measured = q.rotateInverse(Vec3<double>(0, 0, 9.81)) + w_body.cross(Vec3<double>(v, 0, 0));
  EXPECT_NEAR(measured.y, 0.0, 1e-9);  // no lateral component: the accelerometer sees no bank
  pre.setForwardSpeed(v);
  double trust;
  const Vec3<double> out = pre.apply(p, w_body, measured, q.rotateInverse(Vec3<double>(0, 0, 1)), 0.01, &trust);
  const Vec3<double> expected = q.rotateInverse(Vec3<double>(0, 0, 9.81));
  EXPECT_NEAR((out - expected).norm(), 0.0, 1e-9);
  EXPECT_EQ(trust, 1.0);
  // Without a speed and with the turn heuristic enabled, trust falls in a sustained turn.
  AccelPreprocessor<double> pre2;
  pre2.reset();
  p.turn_rate_threshold_rad_s = 0.1;
  for (int i = 0; i < 1000; ++i) pre2.apply(p, w_body, measured, q.rotateInverse(Vec3<double>(0, 0, 1)), 0.01, &trust);
  EXPECT_LT(trust, 0.5);
}

TEST(Common, RestDetector) {
  RestDetector<double> rd;
  rd.reset();
  RestParams<double> p;
  bool rest = false;
  for (int i = 0; i < 300; ++i) rest = rd.update(p, Vec3<double>(0.01, 0, 0), Vec3<double>(0, 0, 9.81), 9.81, 0.01);
  EXPECT_TRUE(rest);
  EXPECT_FALSE(rd.update(p, Vec3<double>(1, 0, 0), Vec3<double>(0, 0, 9.81), 9.81, 0.01));
}

TEST(Common, MagMonitorRejectsAndAcceptsNewField) {
  MagFieldMonitor<double> m;
  m.reset();
  MagRejectParams<double> p;
  EXPECT_EQ(m.update(p, 50, -0.9, 0.01, true), 1.0);
  for (int i = 0; i < 100; ++i) m.update(p, 50, -0.9, 0.01, true);
  // A magnet: norm +40 %.
  double f = 1;
  for (int i = 0; i < 100; ++i) f = m.update(p, 70, -0.9, 0.01, false);
  EXPECT_EQ(f, 0.0);
  EXPECT_TRUE(m.disturbed());
  // The same new field, consistent while moving for long enough, becomes the reference.
  for (int i = 0; i < 3000; ++i) f = m.update(p, 70, -0.9, 0.01, true);
  EXPECT_EQ(f, 1.0);
  EXPECT_NEAR(m.referenceNorm(), 70, 1.0);
}

TEST(Selection, EveryNameWorksAndParamsAreSettable) {
  for (const auto& name : orientationFilterNames()) {
    auto f = makeOrientationFilter(name);
    ASSERT_TRUE(f) << name;
    EXPECT_EQ(f->name(), name);
    EXPECT_FALSE(f->params().empty());
    EXPECT_TRUE(f->setParam("lever_arm_x_m", 0.0)) << name;
    double v = 1;
    EXPECT_TRUE(f->getParam("lever_arm_x_m", &v));
    EXPECT_EQ(v, 0.0);
    EXPECT_FALSE(f->setParam("no_such_param", 1.0));
  }
  EXPECT_FALSE(makeOrientationFilter("nope"));
  EXPECT_EQ(makeOrientationFilter(defaultOrientationFilterName())->name(), "decoupled");
}

TEST(Mahony, MagnetCannotTilt) {
  // Heading-only magnetometer: a field rotated about a horizontal axis (a magnet below
  // the sensor) must not change the tilt.
  Mahony<double> f;
  const double g[3] = {0, 0, 0}, a[3] = {0, 0, 9.81}, m0[3] = {0, 20, -40};
  f.update(g, a, m0, 0.01);
  MagRejectParams<double> off;
  auto p = f.params();
  p.mag.mag_norm_threshold = 0;  // no rejection: only the projection protects the tilt
  f.setParams(p);
  const double m_bad[3] = {0, 40, -5};  // dip changed by ~55 deg
  for (int i = 0; i < 2000; ++i) f.update(g, a, m_bad, 0.01);
  const Vec3<double> up = f.quaternion().rotateInverse(Vec3<double>(0, 0, 1));
  EXPECT_NEAR(up.z, 1.0, 1e-4);
}

// cfg/Orientation.cfg (dynamic_reconfigure) lists every parameter of every filter with
// the core's default, so a node started without parameters runs the core's defaults.
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

TEST(Selection, CfgMatchesCore) {
  std::ifstream in(ORIENTATION_CFG);
  ASSERT_TRUE(in.good()) << ORIENTATION_CFG;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, double> cfg;
  const std::regex re(R"re(gen\.add\("([a-z0-9_]+)", double_t, 0, "[^"]*", ([-0-9.e+]+), )re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    cfg[(*it)[1]] = std::stod((*it)[2]);
  ASSERT_GT(cfg.size(), 40u);
  for (const auto& name : orientationFilterNames()) {
    for (const auto& p : makeOrientationFilter(name)->params()) {
      ASSERT_TRUE(cfg.count(p.name)) << name << "." << p.name << " missing in Orientation.cfg";
      EXPECT_NEAR(cfg[p.name], p.value, 1e-9 + 1e-6 * std::fabs(p.value)) << name << "." << p.name;
    }
  }
}
