// Madgwick's gradient-descent orientation filter (Madgwick 2010, the thesis's "Filtr 2"),
// MARG and 6D. Like the thesis's Mahony it works in an earth frame with x north, z up
// (NWU, reference field (bx, 0, bz)) and returns the sensor-to-ENU orientation.
// Additions: aligned start from the first accelerometer (+ magnetometer) reading, an
// asynchronous magnetometer step, and robust handling of bad input.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/uncertainty.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct MadgwickParams {
  // Gradient-descent step gain, rad/s (0.1: imu_tools' default).
  S beta = S(0.1);
  GateParams<S> gate;  // the shared input gate; no accelerometer model (lever arm, speed)
  UncertaintyParams<S> uncertainty;

  template <class V>
  void visit(V&& v) {
    v("beta", beta, "gradient descent gain, rad/s");
    gate.visit(v);
    uncertainty.visit(v);
  }
};

template <typename S>
class Madgwick {
 public:
  using Scalar = S;
  using Params = MadgwickParams<S>;
  struct State {
    Quat<S> q_nwu;
    S time_since_mag_s = S(0);
    bool initialised = false;
    bool heading_aligned = false;
  };

  explicit Madgwick(const Params& p = Params()) : p_(p) { lim_.design(p_.gate); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    lim_.design(p_.gate);
  }
  const Params& params() const { return p_; }
  void reset() { s_ = State(); unc_.reset(); }
  // No accelerometer model (accel_preprocessor.h): a forward speed is not used.
  void setForwardSpeed(S) {}

  void update(const S* gyr, const S* acc, S dt) { step(gyr, acc, nullptr, dt); }
  void update(const S* gyr, const S* acc, const S* mag, S dt) { step(gyr, acc, mag, dt); }
  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    if (!(m.squaredNorm() > S(0)) || !alignHeading(m)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.gate.max_dt_s) dt = p_.gate.max_dt_s;
    Quat<S> grad;
    magGradient(s_.q_nwu, m.normalized(), &grad);
    descend(grad, dt);
    unc_.magAccepted();
  }

  Quat<S> quaternion() const { return enuFromNwu(s_.q_nwu); }
  Vec3<S> gyroBias() const { return Vec3<S>(); }
  S tiltStd() const { return unc_.tiltStd(p_.uncertainty); }
  S headingStd() const { return unc_.headingStd(p_.uncertainty); }
  bool initialised() const { return s_.initialised; }
  const State& state() const { return s_; }

 private:
  void step(const S* gyr_in, const S* acc_in, const S* mag_in, S dt) {
    // Input gate: a usable time step and gyro reading (input_gate.h).
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.gate.max_dt_s, S(-1), lim_, Vec3<S>::fromArray(gyr_in), &g2, &new_step)) return;
    const Vec3<S> g = Vec3<S>::fromArray(gyr_in);
    const bool acc_ok = lim_.accOk(Vec3<S>::fromArray(acc_in).squaredNorm());
    const bool mag_ok = validMag(mag_in);
    if (!s_.initialised) {
      if (!acc_ok) return;
      const Vec3<S> m = mag_ok ? Vec3<S>::fromArray(mag_in) : Vec3<S>();
      Quat<S> q;
      quatFromAccMag(Vec3<S>::fromArray(acc_in), mag_ok ? &m : nullptr, &q);
      s_.q_nwu = nwuFromEnu(q);
      s_.initialised = true;
      s_.heading_aligned = mag_ok;
      if (mag_ok) unc_.magAccepted();
      return;
    }
    s_.time_since_mag_s += dt;
    const Quat<S>& q = s_.q_nwu;
    // Rate of change from the gyro: 0.5 q (0, w).
    Quat<S> qdot(S(0.5) * (-q.x * g.x - q.y * g.y - q.z * g.z), S(0.5) * (q.w * g.x + q.y * g.z - q.z * g.y),
                 S(0.5) * (q.w * g.y - q.x * g.z + q.z * g.x), S(0.5) * (q.w * g.z + q.x * g.y - q.y * g.x));
    Quat<S> grad(0, 0, 0, 0);
    if (acc_ok) {
      accGradient(q, Vec3<S>::fromArray(acc_in).normalized(), &grad);
      if (mag_ok) {
        const Vec3<S> m = Vec3<S>::fromArray(mag_in);
        if (alignHeading(m)) {
          Quat<S> gm;
          magGradient(s_.q_nwu, m.normalized(), &gm);
          grad = Quat<S>(grad.w + gm.w, grad.x + gm.x, grad.y + gm.y, grad.z + gm.z);
          s_.time_since_mag_s = S(0);
          unc_.magAccepted();
        }
      }
      const S n = grad.norm();
      if (n > S(0)) {
        const S k = p_.beta / n;
        qdot = Quat<S>(qdot.w - k * grad.w, qdot.x - k * grad.x, qdot.y - k * grad.y, qdot.z - k * grad.z);
      }
    }
    unc_.step(dt, acc_ok ? S(1) : S(0));
    const Quat<S>& q0 = s_.q_nwu;
    Quat<S> qn(q0.w + qdot.w * dt, q0.x + qdot.x * dt, q0.y + qdot.y * dt, q0.z + qdot.z * dt);
    qn = qn.normalized();
    if (qn.isFinite()) s_.q_nwu = qn;
  }

  void descend(const Quat<S>& grad, S dt) {
    const S n = grad.norm();
    if (!(n > S(0)) || !(dt > S(0))) return;
    const S k = p_.beta * dt / n;
    const Quat<S>& q = s_.q_nwu;
    Quat<S> qn(q.w - k * grad.w, q.x - k * grad.x, q.y - k * grad.y, q.z - k * grad.z);
    qn = qn.normalized();
    if (qn.isFinite()) s_.q_nwu = qn;
  }

  // J_g^T f_g for the gravity objective f_g = R^T (0,0,1) - a.
  static void accGradient(const Quat<S>& q, const Vec3<S>& a, Quat<S>* out) {
    const S q0 = q.w, q1 = q.x, q2 = q.y, q3 = q.z;
    const S f1 = S(2) * (q1 * q3 - q0 * q2) - a.x;
    const S f2 = S(2) * (q0 * q1 + q2 * q3) - a.y;
    const S f3 = S(1) - S(2) * (q1 * q1 + q2 * q2) - a.z;
    *out = Quat<S>(-S(2) * q2 * f1 + S(2) * q1 * f2,
                   S(2) * q3 * f1 + S(2) * q0 * f2 - S(4) * q1 * f3,
                   -S(2) * q0 * f1 + S(2) * q3 * f2 - S(4) * q2 * f3,
                   S(2) * q1 * f1 + S(2) * q2 * f2);
  }
  // J_b^T f_b for the field objective f_b = R^T (bx, 0, bz) - m.
  static void magGradient(const Quat<S>& q, const Vec3<S>& m, Quat<S>* out) {
    const S q0 = q.w, q1 = q.x, q2 = q.y, q3 = q.z;
    const Vec3<S> h = q.rotate(m);
    const S bx = sm::sqrt(h.x * h.x + h.y * h.y), bz = h.z;
    const S f4 = S(2) * bx * (S(0.5) - q2 * q2 - q3 * q3) + S(2) * bz * (q1 * q3 - q0 * q2) - m.x;
    const S f5 = S(2) * bx * (q1 * q2 - q0 * q3) + S(2) * bz * (q0 * q1 + q2 * q3) - m.y;
    const S f6 = S(2) * bx * (q0 * q2 + q1 * q3) + S(2) * bz * (S(0.5) - q1 * q1 - q2 * q2) - m.z;
    *out = Quat<S>(
        -S(2) * bz * q2 * f4 + (-S(2) * bx * q3 + S(2) * bz * q1) * f5 + S(2) * bx * q2 * f6,
        S(2) * bz * q3 * f4 + (S(2) * bx * q2 + S(2) * bz * q0) * f5 + (S(2) * bx * q3 - S(4) * bz * q1) * f6,
        (-S(4) * bx * q2 - S(2) * bz * q0) * f4 + (S(2) * bx * q1 + S(2) * bz * q3) * f5 +
            (S(2) * bx * q0 - S(4) * bz * q2) * f6,
        (-S(4) * bx * q3 + S(2) * bz * q1) * f4 + (-S(2) * bx * q0 + S(2) * bz * q2) * f5 + S(2) * bx * q1 * f6);
  }

  // First usable magnetometer reading of a filter started without one: turn to it.
  bool alignHeading(const Vec3<S>& m) {
    if (s_.heading_aligned) return true;
    Quat<S> q_enu = quaternion();
    const Vec3<S> me = q_enu.rotate(m);
    if (!(me.x * me.x + me.y * me.y > S(0))) return false;
    s_.q_nwu = nwuFromEnu((Quat<S>::aboutZ(sm::atan2(me.x, me.y)) * q_enu).normalized());
    s_.heading_aligned = true;
    s_.time_since_mag_s = S(0);
    unc_.magAccepted();
    return false;
  }

  Params p_;
  InputLimits<S> lim_;
  State s_;
  UncertaintyTracker<S> unc_;
};

}  // namespace orientation
}  // namespace imu_fusion
