// Quaternion / Euler utilities (thesis 3.1, 3.8-3.10), the shared building blocks, and
// the runtime filter selection.
#include <gtest/gtest.h>

#include <cmath>

#include "driven_preprocessor.h"
#include "imu_fusion/gravity.h"
#include "imu_fusion/orientation/accel_preprocessor.h"
#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/mag_field_monitor.h"
#include "imu_fusion/orientation/rest_detector.h"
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
  DrivenPreprocessor<double> pre;
  AccelParams<double> p;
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
  DrivenPreprocessor<double> pre;
  AccelParams<double> p;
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
  DrivenPreprocessor<double> pre;
  AccelParams<double> p;
  p.lever_arm_x_m = p.lever_arm_y_m = p.lever_arm_z_m = 0;
  double trust = 0;
  const Vec3<double> acc(0.1, -0.2, 9.7);
  const Vec3<double> out = pre.apply(p, Vec3<double>(1, 2, 3), acc, Vec3<double>(0, 0, 1), 0.01, &trust);
  EXPECT_EQ(out.x, acc.x);
  EXPECT_EQ(out.y, acc.y);
  EXPECT_EQ(out.z, acc.z);
  EXPECT_EQ(trust, 1.0);
}

// A parameter set between two readings applies from the next one: a reading accepted
// under the 10 % norm threshold is disturbed under a 5 % one.
TEST(Common, MagMonitorParameterChangeAppliesAtOnce) {
  MagFieldMonitor<double> m;
  m.reset();
  MagRejectParams<double> p;
  for (int i = 0; i < 1000; ++i) m.update(p, 50, -0.9, 0.01, false);
  double f = 0;
  for (int i = 0; i < 20; ++i) f = m.update(p, 53.5, -0.9, 0.01, false);  // 7 % above
  EXPECT_EQ(f, 1.0);
  EXPECT_FALSE(m.disturbed());
  p.mag_norm_threshold = 0.05;
  p.mag_current_tau_s = 0;  // no low-pass: the reading as it is
  EXPECT_EQ(m.update(p, 53.5, -0.9, 0.01, false), 0.0);
  EXPECT_TRUE(m.disturbed());
}

TEST(Common, CoordinatedTurnCompensation) {
  DrivenPreprocessor<double> pre;
  AccelParams<double> p;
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
  DrivenPreprocessor<double> pre2;
  p.turn_rate_threshold_rad_s = 0.1;
  for (int i = 0; i < 1000; ++i) pre2.apply(p, w_body, measured, q.rotateInverse(Vec3<double>(0, 0, 1)), 0.01, &trust);
  EXPECT_LT(trust, 0.5);
}

TEST(Common, RestDetector) {
  RestDetector<double> rd;
  rd.reset();
  RestParams<double> p;
  RestCoefficients<double> c;
  c.design(p, 9.81, 0.01);
  bool rest = false;
  for (int i = 0; i < 300; ++i) rest = rd.update(c, Vec3<double>(0.01, 0, 0), Vec3<double>(0, 0, 9.81), 0.01);
  EXPECT_TRUE(rest);
  EXPECT_TRUE(rd.atRest(p));
  EXPECT_FALSE(rd.update(c, Vec3<double>(1, 0, 0), Vec3<double>(0, 0, 9.81), 0.01));
  // A steady but tilted-away |a| (2 g) is no rest either.
  rd.reset();
  for (int i = 0; i < 300; ++i) rest = rd.update(c, Vec3<double>(0.01, 0, 0), Vec3<double>(0, 0, 19.62), 0.01);
  EXPECT_FALSE(rest);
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

// The one time-step policy: integrate, skip (repeated / slightly older), reset on a jump
// back of time_jump_back_s or more, reset on a forward gap beyond max_dt_s.
TEST(Common, TimeStepPolicy) {
  GateParams<double> p;
  EXPECT_EQ(classifyStep(0.01, p), StepAction::kIntegrate);
  EXPECT_EQ(classifyStep(p.max_dt_s, p), StepAction::kIntegrate);
  EXPECT_EQ(classifyStep(p.max_dt_s + 1e-6, p), StepAction::kResetGap);
  EXPECT_EQ(classifyStep(0.0, p), StepAction::kSkip);
  EXPECT_EQ(classifyStep(-0.5, p), StepAction::kSkip);
  EXPECT_EQ(classifyStep(-p.time_jump_back_s, p), StepAction::kResetJumpBack);
  EXPECT_EQ(classifyStep(-3600.0, p), StepAction::kResetJumpBack);
  // Every filter carries the same two parameters with the same defaults.
  for (const auto& name : orientationFilterNames()) {
    double back = 0, gap = 0;
    auto f = makeOrientationFilter(name);
    ASSERT_TRUE(f->getParam("time_jump_back_s", &back)) << name;
    ASSERT_TRUE(f->getParam("max_dt_s", &gap)) << name;
    EXPECT_EQ(back, 1.0) << name;
    EXPECT_EQ(gap, 0.5) << name;
  }
}

// One gravity constant: the filters that use gravity default to standard gravity.
TEST(Common, GravityIsStandardGravity) {
  for (const auto& name : orientationFilterNames()) {
    double g = 0;
    if (makeOrientationFilter(name)->getParam("gravity_mps2", &g)) EXPECT_EQ(g, imu_fusion::kStandardGravityMps2) << name;
  }
  EXPECT_EQ(defaultGravityMps2<float>(), 9.80665f);
}

TEST(Selection, EveryNameWorksAndParamsAreSettable) {
  for (const auto& name : orientationFilterNames()) {
    auto f = makeOrientationFilter(name);
    ASSERT_TRUE(f) << name;
    EXPECT_EQ(f->name(), name);
    EXPECT_FALSE(f->params().empty());
    EXPECT_TRUE(f->setParam("max_dt_s", 0.25)) << name;
    double v = 1;
    EXPECT_TRUE(f->getParam("max_dt_s", &v));
    EXPECT_EQ(v, 0.25);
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
  // Doubles as numbers, booleans (bool_t) as True/False: the cores take both as doubles.
  const std::regex re(R"re(gen\.add\("([a-z0-9_]+)", (?:double_t|bool_t), 0, "[^"]*", ([-0-9.e+]+|True|False)[,)])re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[2];
    cfg[(*it)[1]] = v == "True" ? 1.0 : v == "False" ? 0.0 : std::stod(v);
  }
  ASSERT_GT(cfg.size(), 40u);
  for (const auto& name : orientationFilterNames()) {
    for (const auto& p : makeOrientationFilter(name)->params()) {
      ASSERT_TRUE(cfg.count(p.name)) << name << "." << p.name << " missing in Orientation.cfg";
      EXPECT_NEAR(cfg[p.name], p.value, 1e-9 + 1e-6 * std::fabs(p.value)) << name << "." << p.name;
    }
  }
}

// Each parameter's description in cfg/Orientation.cfg ends with the list of the filters
// it applies to ("[decoupled, mahony]"): exactly the filters that have the parameter.
TEST(Selection, CfgListsExactlyTheFiltersThatUseEachParameter) {
  std::ifstream in(ORIENTATION_CFG);
  ASSERT_TRUE(in.good()) << ORIENTATION_CFG;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, std::string> listed;
  const std::regex re(R"re(gen\.add\("([a-z0-9_]+)", (?:double_t|bool_t), 0, "[^"]*\[([a-z, ]+)\]", )re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    listed[(*it)[1]] = (*it)[2];
  ASSERT_GT(listed.size(), 40u);
  for (const auto& entry : listed) {
    std::string users;
    for (const auto& name : orientationFilterNames()) {
      double v;
      if (makeOrientationFilter(name)->getParam(entry.first, &v)) users += (users.empty() ? "" : ", ") + name;
    }
    EXPECT_EQ(entry.second, users) << entry.first;
  }
}
