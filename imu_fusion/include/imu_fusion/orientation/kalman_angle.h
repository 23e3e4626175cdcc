// The per-angle Kalman filter the thesis cites ([23], K. Lauszus's two-state filter):
// for each of roll, pitch and yaw a state [angle, rate bias] is predicted with the
// gyro's Euler angle rate and corrected by the accelerometer's roll/pitch and the
// tilt-compensated magnetometer yaw. Process noise q_angle, q_bias and measurement noise
// r_measure are per-second variances (rate independent). 6D: yaw from the gyro only.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/euler_kinematics.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct KalmanAngleParams {
  // Angle process noise, rad^2/s.
  S q_angle = S(0.001);
  // Rate-bias process noise, (rad/s)^2/s.
  S q_bias = S(0.003);
  // Accelerometer angle measurement variance, rad^2.
  S r_acc = S(0.03);
  // Magnetometer yaw measurement variance, rad^2.
  S r_mag = S(0.03);
  // Largest rate bias the filter may estimate, rad/s.
  S bias_limit_rad_s = S(0.1);
  GateParams<S> gate;  // the shared input gate; no accelerometer model (lever arm, speed)

  template <class V>
  void visit(V&& v) {
    v("q_angle", q_angle, "angle process noise, rad^2/s");
    v("q_bias", q_bias, "rate bias process noise, rad^2/s^3");
    v("r_acc", r_acc, "accelerometer angle measurement variance, rad^2");
    v("r_mag", r_mag, "magnetometer yaw measurement variance, rad^2");
    v("kalman_bias_limit_rad_s", bias_limit_rad_s, "kalman: largest estimated rate bias, rad/s");
    gate.visit(v);
  }
};

// One angle's two-state filter.
template <typename S>
struct AngleKalman {
  S angle = S(0), bias = S(0);
  S p00 = S(1), p01 = S(0), p10 = S(0), p11 = S(0.01);
  void predict(S rate, S dt, S q_angle, S q_bias) {
    angle += (rate - bias) * dt;
    p00 += dt * (dt * p11 - p01 - p10 + q_angle);
    p01 -= dt * p11;
    p10 -= dt * p11;
    p11 += q_bias * dt;
  }
  // y: the (wrapped) innovation measurement - angle.
  void correct(S y, S r, S bias_limit) {
    const S s = p00 + r;
    if (!(s > S(0))) return;
    const S k0 = p00 / s, k1 = p10 / s;
    angle += k0 * y;
    bias = clampValue(bias + k1 * y, -bias_limit, bias_limit);
    const S p00_ = p00, p01_ = p01;
    p00 -= k0 * p00_;
    p01 -= k0 * p01_;
    p10 -= k1 * p00_;
    p11 -= k1 * p01_;
  }
  bool finite() const {
    return sm::isFinite(angle) && sm::isFinite(bias) && sm::isFinite(p00) && sm::isFinite(p01) &&
           sm::isFinite(p10) && sm::isFinite(p11);
  }
};

template <typename S>
class KalmanAngle {
 public:
  using Scalar = S;
  using Params = KalmanAngleParams<S>;
  struct State {
    AngleKalman<S> roll, pitch, yaw;
    bool initialised = false;
    bool heading_aligned = false;
  };

  explicit KalmanAngle(const Params& p = Params()) : p_(p) { lim_.design(p_.gate); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    lim_.design(p_.gate);
  }
  const Params& params() const { return p_; }
  void reset() { s_ = State(); }
  // No accelerometer model (accel_preprocessor.h): a forward speed is not used.
  void setForwardSpeed(S) {}

  void update(const S* gyr, const S* acc, S dt) {
    // Input gate: a usable time step and gyro reading (input_gate.h).
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.gate.max_dt_s, S(-1), lim_, Vec3<S>::fromArray(gyr), &g2, &new_step)) return;
    const bool acc_ok = lim_.accOk(Vec3<S>::fromArray(acc).squaredNorm());
    if (!s_.initialised) {
      if (!acc_ok) return;
      accAngles(Vec3<S>::fromArray(acc), &s_.roll.angle, &s_.pitch.angle);
      s_.roll.p00 = s_.pitch.p00 = p_.r_acc;
      s_.yaw.p00 = pi<S>() * pi<S>();
      s_.initialised = true;
      return;
    }
    const State saved = s_;
    const Euler<S> r = eulerRates(euler(), Vec3<S>::fromArray(gyr));
    s_.roll.predict(r.roll_rad, dt, p_.q_angle, p_.q_bias);
    s_.pitch.predict(r.pitch_rad, dt, p_.q_angle, p_.q_bias);
    s_.yaw.predict(r.yaw_rad, dt, p_.q_angle, p_.q_bias);
    renormalize();
    if (acc_ok) {
      S roll_a, pitch_a;
      accAngles(Vec3<S>::fromArray(acc), &roll_a, &pitch_a);
      s_.roll.correct(wrapAngle(roll_a - s_.roll.angle), p_.r_acc, p_.bias_limit_rad_s);
      s_.pitch.correct(wrapAngle(pitch_a - s_.pitch.angle), p_.r_acc, p_.bias_limit_rad_s);
      renormalize();
    }
    if (!(s_.roll.finite() && s_.pitch.finite() && s_.yaw.finite())) s_ = saved;
  }

  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    S yaw_m;
    if (!magYaw(Vec3<S>::fromArray(mag), s_.roll.angle, s_.pitch.angle, &yaw_m)) return;
    if (!s_.heading_aligned) {
      s_.yaw.angle = yaw_m;
      s_.yaw.p00 = p_.r_mag;
      s_.heading_aligned = true;
      return;
    }
    const AngleKalman<S> saved = s_.yaw;
    s_.yaw.correct(wrapAngle(yaw_m - s_.yaw.angle), p_.r_mag, p_.bias_limit_rad_s);
    s_.yaw.angle = wrapAngle(s_.yaw.angle);
    if (!s_.yaw.finite()) s_.yaw = saved;
  }

  void update(const S* gyr, const S* acc, const S* mag, S dt) {
    update(gyr, acc, dt);
    updateMag(mag);
  }

  Euler<S> euler() const {
    Euler<S> e;
    e.roll_rad = s_.roll.angle;
    e.pitch_rad = s_.pitch.angle;
    e.yaw_rad = s_.yaw.angle;
    return e;
  }
  Quat<S> quaternion() const { return quatFromEuler(euler()); }
  // The filter estimates biases of the Euler angle rates, not of the gyro axes, so it
  // reports no gyro bias (the node then passes the gyro through uncorrected).
  Vec3<S> gyroBias() const { return Vec3<S>(); }
  Vec3<S> eulerRateBias() const { return Vec3<S>(s_.roll.bias, s_.pitch.bias, s_.yaw.bias); }
  S tiltStd() const {
    const S v = s_.roll.p00 > s_.pitch.p00 ? s_.roll.p00 : s_.pitch.p00;
    return clampValue(sm::sqrt(v > S(0) ? v : S(0)), S(0), pi<S>());
  }
  S headingStd() const {
    if (!s_.heading_aligned) return pi<S>();
    return clampValue(sm::sqrt(s_.yaw.p00 > S(0) ? s_.yaw.p00 : S(0)), S(0), pi<S>());
  }
  bool initialised() const { return s_.initialised; }
  const State& state() const { return s_; }

 private:
  // Keeps pitch in [-90, 90] deg after a prediction crossed it.
  void renormalize() {
    Euler<S> e = euler();
    const Euler<S> n = normalizeEuler(e);
    s_.roll.angle = n.roll_rad;
    s_.pitch.angle = n.pitch_rad;
    s_.yaw.angle = n.yaw_rad;
  }

  Params p_;
  InputLimits<S> lim_;
  State s_;
};

}  // namespace orientation
}  // namespace imu_fusion
