// The thesis's complementary filter (eq. 3.19), applied per Euler angle:
//   theta_{n+1} = alpha * theta_acc_n + (1 - alpha) * (theta_n + omega_n * dt)
// with roll and pitch measured by the accelerometer and yaw by the tilt-compensated
// magnetometer. alpha is derived from a time constant (alpha = dt / (tau + dt)) so the
// behaviour does not depend on the sample rate; omega are the Euler angle rates of the
// gyro (not the raw body rates, which are only equal near level). The blend uses the
// wrapped angle difference so that +-180 deg does not jump. 6D: yaw from the gyro only.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/euler_kinematics.h"
#include "imu_fusion/orientation/uncertainty.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct ComplementaryParams {
  // Time constant of the accelerometer blend, s (alpha = dt / (tau + dt)).
  S tau_acc_s = S(1.0);
  // Time constant of the magnetometer (yaw) blend, s.
  S tau_mag_s = S(2.0);
  GateParams<S> gate;  // the shared input gate; no accelerometer model (lever arm, speed)
  UncertaintyParams<S> uncertainty;

  template <class V>
  void visit(V&& v) {
    v("comp_tau_acc_s", tau_acc_s, "complementary: accelerometer blend time constant, s");
    v("comp_tau_mag_s", tau_mag_s, "complementary: magnetometer blend time constant, s");
    gate.visit(v);
    uncertainty.visit(v);
  }
};

template <typename S>
class Complementary {
 public:
  using Scalar = S;
  using Params = ComplementaryParams<S>;
  struct State {
    Euler<S> e;
    S time_since_mag_s = S(0);
    bool initialised = false;
    bool heading_aligned = false;
  };

  explicit Complementary(const Params& p = Params()) : p_(p) { lim_.design(p_.gate); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    lim_.design(p_.gate);
  }
  const Params& params() const { return p_; }
  void reset() { s_ = State(); unc_.reset(); }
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
      accAngles(Vec3<S>::fromArray(acc), &s_.e.roll_rad, &s_.e.pitch_rad);
      s_.e.yaw_rad = S(0);
      s_.initialised = true;
      return;
    }
    s_.time_since_mag_s += dt;
    const Euler<S> r = eulerRates(s_.e, Vec3<S>::fromArray(gyr));
    Euler<S> pred;
    pred.roll_rad = s_.e.roll_rad + r.roll_rad * dt;
    pred.pitch_rad = s_.e.pitch_rad + r.pitch_rad * dt;
    pred.yaw_rad = s_.e.yaw_rad + r.yaw_rad * dt;
    pred = normalizeEuler(pred);
    if (acc_ok) {
      S roll_a, pitch_a;
      accAngles(Vec3<S>::fromArray(acc), &roll_a, &pitch_a);
      const S alpha = dt / (p_.tau_acc_s + dt);
      pred.roll_rad += alpha * wrapAngle(roll_a - pred.roll_rad);
      pred.pitch_rad += alpha * wrapAngle(pitch_a - pred.pitch_rad);
      pred = normalizeEuler(pred);
    }
    unc_.step(dt, acc_ok ? S(1) : S(0));
    if (sm::isFinite(pred.roll_rad) && sm::isFinite(pred.pitch_rad) && sm::isFinite(pred.yaw_rad)) s_.e = pred;
  }

  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    S yaw_m;
    if (!magYaw(Vec3<S>::fromArray(mag), s_.e.roll_rad, s_.e.pitch_rad, &yaw_m)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.gate.max_dt_s) dt = p_.gate.max_dt_s;
    const S alpha = s_.heading_aligned ? dt / (p_.tau_mag_s + dt) : S(1);
    s_.heading_aligned = true;
    s_.e.yaw_rad = wrapAngle(s_.e.yaw_rad + alpha * wrapAngle(yaw_m - s_.e.yaw_rad));
    unc_.magAccepted();
  }

  void update(const S* gyr, const S* acc, const S* mag, S dt) {
    const bool first = !s_.initialised;
    update(gyr, acc, dt);
    if (first && s_.initialised) s_.time_since_mag_s = dt;
    updateMag(mag);
  }

  Quat<S> quaternion() const { return quatFromEuler(s_.e); }
  Vec3<S> gyroBias() const { return Vec3<S>(); }
  S tiltStd() const { return unc_.tiltStd(p_.uncertainty); }
  S headingStd() const { return unc_.headingStd(p_.uncertainty); }
  bool initialised() const { return s_.initialised; }
  const State& state() const { return s_; }

 private:
  Params p_;
  InputLimits<S> lim_;
  State s_;
  UncertaintyTracker<S> unc_;
};

}  // namespace orientation
}  // namespace imu_fusion
