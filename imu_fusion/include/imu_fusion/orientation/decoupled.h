// The stack's default orientation filter ("decoupled"): tilt and heading corrected
// separately, gravity found by low-pass filtering the accelerometer in an almost
// inertial frame, gyro bias learned from the corrections and, quickly, at rest.
//
// Ideas (not code) from VQF (Laidig & Seel 2023): the orientation is split as
//   q = qz(delta) * q_tilt * q_gyr
// where q_gyr integrates the bias-corrected gyro from the sensor frame into an "almost
// inertial" frame I. In I, gravity is constant while linear accelerations of a handheld
// or flying body average out, so a low-pass of the accelerometer expressed in I (time
// constant tau_acc_s) is a clean gravity direction even during motion; q_tilt is then
// set so that this direction is vertical. The magnetometer only turns delta about the
// vertical (it cannot tilt the estimate), with time constant tau_mag_s, and is rejected
// while its norm or dip departs from the learned field (common.h).
//
// Gyro bias: whatever tilt correction keeps being applied is drift, i.e.
// bias seen from the sensor frame; the bias follows it with time constant bias_tau_s
// (slow, motion makes the signal noisy). At rest the gyro reads its bias directly, so
// the bias follows the low-passed resting gyro with rest_bias_tau_s.
//
// Coordinated turns and the lever arm are handled by the shared AccelPreprocessor; the
// accelerometer's trust factor slows the low-pass (trusting it less).
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/common.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/uncertainty.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct DecoupledParams {
  // Low-pass time constant of the accelerometer in the almost-inertial frame, s.
  S tau_acc_s = S(3.0);
  // Heading (magnetometer) correction time constant, s.
  S tau_mag_s = S(15.0);
  // Time constant with which the bias follows persistent tilt/heading corrections, s.
  S bias_tau_s = S(300.0);
  // Bias learning time constant at rest, s.
  S rest_bias_tau_s = S(3.0);
  // Largest bias the filter will learn on each axis, rad/s (2 deg/s).
  S bias_limit_rad_s = S(0.035);

  CommonParams<S> common;
  RestParams<S> rest;
  MagRejectParams<S> mag;
  UncertaintyParams<S> uncertainty;

  template <class V>
  void visit(V&& v) {
    v("tau_acc_s", tau_acc_s, "accelerometer low-pass time constant in the inertial frame, s");
    v("tau_mag_s", tau_mag_s, "heading correction time constant, s");
    v("bias_tau_s", bias_tau_s, "bias learning time constant in motion, s");
    v("rest_bias_tau_s", rest_bias_tau_s, "bias learning time constant at rest, s");
    v("bias_limit_rad_s", bias_limit_rad_s, "largest learnable gyro bias per axis, rad/s");
    common.visit(v);
    rest.visit(v);
    mag.visit(v);
    uncertainty.visit(v);
  }
};

template <typename S>
class Decoupled {
 public:
  using Scalar = S;
  using Params = DecoupledParams<S>;
  struct State {
    Quat<S> q_gyr;          // sensor -> almost-inertial frame I
    Quat<S> q_tilt;         // I -> tilt-corrected frame E'
    S delta_rad = S(0);     // heading correction E' -> ENU
    LowPass2Vec3<S> acc_lp_i;  // low-passed specific force in I, m/s^2
    Vec3<S> bias;           // gyro bias estimate, rad/s
    Vec3<S> last_gyr;
    S time_since_mag_s = S(0);
    // Start-up: during the first tau_acc_s the accelerometer is averaged (a running mean
    // instead of the low-pass), so that the tilt is accurate within a fraction of a
    // second instead of inheriting the noise of the first sample for seconds.
    S startup_time_s = S(0);
    S startup_count = S(0);
    bool initialised = false;
    bool heading_aligned = false;
  };
  // Coefficients derived from Params and the time step, recomputed only when dt changes.
  struct Coefficients {
    S dt = S(-1);
    LowPass2Coefficients<S> acc_lp;
    S k_rest = S(0);
  };

  explicit Decoupled(const Params& p = Params()) : p_(p) { reset(); }
  void setParams(const Params& p) { p_ = p; c_.dt = S(-1); }
  const Params& params() const { return p_; }
  void reset() {
    s_ = State();
    c_ = Coefficients();
    pre_.reset();
    rest_.reset();
    mag_mon_.reset();
    unc_.reset();
  }
  void setForwardSpeed(S speed_mps) { pre_.setForwardSpeed(speed_mps); }

  void update(const S* gyr, const S* acc, S dt) {
    if (!validGyro(p_.common, gyr) || !sm::isFinite(dt) || !(dt > S(0))) return;
    if (dt > p_.common.max_dt_s) dt = p_.common.max_dt_s;
    const Vec3<S> g = Vec3<S>::fromArray(gyr);
    const bool acc_ok = validAcc(p_.common, acc);
    if (!s_.initialised) {
      if (!acc_ok) return;
      const Vec3<S> a = Vec3<S>::fromArray(acc);
      Quat<S> q;
      quatFromAccMag(a, static_cast<const Vec3<S>*>(nullptr), &q);
      s_.q_gyr = Quat<S>();
      s_.q_tilt = q;
      updateCoefficients(dt);
      s_.acc_lp_i.init(a);
      s_.last_gyr = g;
      s_.initialised = true;
      return;
    }
    if (sm::fabs(dt - c_.dt) > S(0.01) * c_.dt) updateCoefficients(dt);  // jitter < 1 %: keep
    s_.last_gyr = g;
    s_.time_since_mag_s += dt;

    // Strapdown integration of the bias-corrected gyro into I.
    const Vec3<S> gc = g - s_.bias;
    Quat<S> qg = s_.q_gyr * Quat<S>::fromRotationVectorFast(gc * dt);
    qg = qg.normalized();
    if (qg.isFinite()) s_.q_gyr = qg;

    S w_a = S(0);
    if (acc_ok) {
      const Quat<S> q_tg = s_.q_tilt * s_.q_gyr;
      const Vec3<S> up_body = q_tg.rotateInverse(Vec3<S>(0, 0, 1));
      S trust = S(1);
      const Vec3<S> a = pre_.apply(p_.common, g, Vec3<S>::fromArray(acc), up_body, dt, &trust);
      const bool resting = rest_.update(p_.rest, g, a, p_.common.gravity_mps2, dt);
      // No gating by |a|: dropping the samples where |a| is far from g would bias the
      // average (accelerations along gravity are the ones dropped). Trust < 1 (turning
      // without a known speed) pulls the input towards the current output instead.
      w_a = trust;
      // Low-pass of the specific force in the almost-inertial frame.
      Vec3<S> a_i = s_.q_gyr.rotate(a);
      if (trust < S(1)) a_i = s_.acc_lp_i.y + (a_i - s_.acc_lp_i.y) * trust;
      if (s_.startup_time_s < p_.tau_acc_s) {
        s_.startup_time_s += dt;
        s_.startup_count += S(1);
        s_.acc_lp_i.init(s_.acc_lp_i.y + (a_i - s_.acc_lp_i.y) * (S(1) / (s_.startup_count + S(1))));
      } else {
        s_.acc_lp_i.step(c_.acc_lp, a_i);
      }
      if (!s_.acc_lp_i.isFinite()) s_.acc_lp_i.init(a_i);
      // Tilt correction: make the filtered gravity direction vertical.
      const Vec3<S> a_e = s_.q_tilt.rotate(s_.acc_lp_i.y).normalized();
      if (a_e.squaredNorm() > S(0.5)) {
        const Quat<S> corr = quatFromTwoVectors(a_e, Vec3<S>(0, 0, 1));
        const Quat<S> qt = (corr * s_.q_tilt).normalized();
        if (qt.isFinite()) {
          s_.q_tilt = qt;
          // Persistent correction = drift: feed the bias (the correction's rotation
          // vector, small angle, seen from the sensor frame).
          if (p_.bias_tau_s > S(0) && !resting) {
            const Vec3<S> theta_e(corr.x * S(2), corr.y * S(2), S(0));
            s_.bias -= q_tg.rotateInverse(theta_e) * (S(1) / p_.bias_tau_s);
          }
        }
      }
      if (resting) s_.bias += (rest_.gyrLowPass() - s_.bias) * c_.k_rest;
      clampBias();
    }
    unc_.step(dt, w_a);
  }

  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    const S n = m.norm();
    if (!(n > S(0))) return;
    const Quat<S> q_tg = s_.q_tilt * s_.q_gyr;
    const Vec3<S> me = q_tg.rotate(m);
    const S horiz2 = me.x * me.x + me.y * me.y;
    if (!(horiz2 > S(1e-6) * n * n)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.common.max_dt_s) dt = p_.common.max_dt_s;
    const S measured = sm::atan2(me.x, me.y);
    if (!s_.heading_aligned) {
      s_.delta_rad = measured;
      s_.heading_aligned = true;
      mag_mon_.update(p_.mag, n, me.z / n, S(0), false);
      unc_.magAccepted();
      return;
    }
    const S rate = p_.mag.mag_new_field_min_rate_rad_s;
    const S f = mag_mon_.update(p_.mag, n, me.z / n, dt, s_.last_gyr.squaredNorm() > rate * rate);
    if (!(f > S(0))) return;
    unc_.magAccepted();
    const S err = wrapAngle(measured - s_.delta_rad);
    const S k = mag_gain_.get(p_.tau_mag_s / f, dt);
    const S step = err * k;
    s_.delta_rad = wrapAngle(s_.delta_rad + step);
    // The heading correction is not fed into the bias: magnetometer heading errors
    // (calibration, field gradients) are larger than what a gyro bias drifts.
  }

  void update(const S* gyr, const S* acc, const S* mag, S dt) {
    update(gyr, acc, dt);
    updateMag(mag);
  }

  Quat<S> quaternion() const {
    return (Quat<S>::aboutZ(s_.delta_rad) * s_.q_tilt * s_.q_gyr).normalized();
  }
  Vec3<S> gyroBias() const { return s_.bias; }
  S tiltStd() const { return unc_.tiltStd(p_.uncertainty); }
  S headingStd() const { return unc_.headingStd(p_.uncertainty); }
  bool initialised() const { return s_.initialised; }
  bool atRest() const { return rest_.atRest(p_.rest); }
  bool magDisturbed() const { return mag_mon_.disturbed(); }
  const State& state() const { return s_; }

 private:
  void updateCoefficients(S dt) {
    c_.dt = dt;
    c_.acc_lp.design(p_.tau_acc_s, dt);
    c_.k_rest = lowPassGain(p_.rest_bias_tau_s, dt);
  }
  void clampBias() {
    const S l = p_.bias_limit_rad_s;
    s_.bias.x = clampValue(s_.bias.x, -l, l);
    s_.bias.y = clampValue(s_.bias.y, -l, l);
    s_.bias.z = clampValue(s_.bias.z, -l, l);
    if (!s_.bias.isFinite()) s_.bias = Vec3<S>();
  }

  Params p_;
  State s_;
  Coefficients c_;
  AccelPreprocessor<S> pre_;
  RestDetector<S> rest_;
  MagFieldMonitor<S> mag_mon_;
  UncertaintyTracker<S> unc_;
  CachedLowPassGain<S> mag_gain_;
};

}  // namespace orientation
}  // namespace imu_fusion
