// Mahony's nonlinear complementary filter with PI feedback, as the thesis writes it
// (eqs. 3.12-3.18), one step per equation:
//   3.12  h = q m q*, b = (|h_xy|, 0, h_z)       the field in the earth frame, its reference
//   3.13  w = q* b q                               the reference field seen from the sensor
//   3.14  v = q* z q                               gravity (up) seen from the sensor
//   3.15  e = a x v + m x w                        the error
//   3.17  I += ki e dt                             the integral (the negated gyro bias)
//   3.16  omega' = omega + kp e + I                the corrected rate
//   3.18  q += dt/2 q (0, omega'), q /= |q|       integration and normalisation
// with the improvements the thesis found it needed (3.3) and what makes it robust, each
// a named step below:
//   - larger PI gains during fast rotation (fast_rotation_threshold_rad_s/_factor),
//   - anti-windup: the integral is bounded and only integrates while the motion is gentle,
//   - lever-arm and coordinated-turn acceleration removal (accel_preprocessor.h),
//   - aligned start from the first accelerometer (+ magnetometer) reading,
//   - the magnetometer corrects heading only (its error projected on the vertical),
//   - accelerometer down-weighting while |a| is far from g, magnetometer rejection while
//     its norm or dip departs from the learned field (mag_field_monitor.h),
//   - gyro bias learned directly from the resting gyro (rest_detector.h),
//   - a temporary gain boost after a long accelerometer rejection (quick recovery).
//
// The thesis's global frame has x north and z up (NWU); the filter keeps that frame
// internally and quaternion() returns the sensor-to-ENU orientation. The thesis sums the
// error per sample (Ki sum e); here the integral is Ki * integral of e dt so the gain
// does not depend on the sample rate (Ki_thesis = Ki * T_sample).
#pragma once

#include "imu_fusion/orientation/accel_preprocessor.h"
#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/low_pass.h"
#include "imu_fusion/orientation/mag_field_monitor.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/rest_detector.h"
#include "imu_fusion/orientation/scalar_math.h"
#include "imu_fusion/orientation/uncertainty.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct MahonyParams {
  // Proportional gain, rad/s per rad of error (tilt time constant about 1/kp = 10 s).
  S kp = S(0.1);
  // Integral gain, rad/s per rad s.
  S ki = S(0.005);
  // Above this gyro rate the PI gains are multiplied by fast_rotation_factor (thesis 3.3).
  S fast_rotation_threshold_rad_s = S(3.0);
  S fast_rotation_factor = S(1.5);
  // Anti-windup: bound of each axis of the integral term (= the largest learnable gyro
  // bias), rad/s ...
  S integral_limit_rad_s = S(0.05);
  // ... and conditional integration: the integral only learns while the motion is
  // gentle (gyro below integral_max_rate_rad_s, | |a| - g | below integral_acc_band * g),
  // since during vigorous motion the error is acceleration, not bias.
  S integral_max_rate_rad_s = S(0.5);
  S integral_acc_band = S(0.05);
  // Accelerometer weight 1 while ||a| - g| <= acc_full_weight_band * g, 0 beyond
  // acc_zero_weight_band * g, linear in between.
  // Wide on purpose: dropping samples by |a| biases the correction (the samples with
  // acceleration along gravity are the ones dropped), so only gross shocks are rejected.
  S acc_full_weight_band = S(1.0);
  S acc_zero_weight_band = S(3.0);
  // Magnetometer gain relative to kp (and ki).
  S mag_gain_factor = S(1.0);
  // The magnetometer corrects heading only (a magnet cannot tilt); false: the thesis's
  // full 3-axis magnetometer error.
  bool mag_heading_only = true;
  // At rest the bias estimate follows the low-passed gyro with this time constant, s.
  S rest_bias_tau_s = S(3.0);
  // After the accelerometer was rejected for longer than recovery_trigger_s, kp is
  // multiplied by up to recovery_factor, decaying over recovery_time_s.
  S recovery_trigger_s = S(1.0);
  S recovery_factor = S(5.0);
  S recovery_time_s = S(2.0);

  GateParams<S> gate;
  AccelParams<S> acc;
  RestParams<S> rest;
  MagRejectParams<S> mag;
  UncertaintyParams<S> uncertainty;

  template <class V>
  void visit(V&& v) {
    v("kp", kp, "proportional gain, 1/s");
    v("ki", ki, "integral gain, 1/s^2");
    v("fast_rotation_threshold_rad_s", fast_rotation_threshold_rad_s, "fast rotation gain threshold, rad/s");
    v("fast_rotation_factor", fast_rotation_factor, "PI gain multiplier during fast rotation");
    v("integral_limit_rad_s", integral_limit_rad_s, "anti-windup bound of the integral, rad/s");
    v("integral_max_rate_rad_s", integral_max_rate_rad_s, "integral learns only below this gyro rate, rad/s");
    v("integral_acc_band", integral_acc_band, "integral learns only while | |a|-g |/g is below this");
    v("acc_full_weight_band", acc_full_weight_band, "| |a|-g |/g below which the accelerometer has full weight");
    v("acc_zero_weight_band", acc_zero_weight_band, "| |a|-g |/g above which the accelerometer is ignored");
    v("mag_gain_factor", mag_gain_factor, "magnetometer gain relative to kp/ki");
    v("mag_heading_only", mag_heading_only, "1: magnetometer corrects heading only");
    v("rest_bias_tau_s", rest_bias_tau_s, "bias learning time constant at rest, s");
    v("recovery_trigger_s", recovery_trigger_s, "accelerometer rejection that triggers a recovery boost, s");
    v("recovery_factor", recovery_factor, "kp multiplier right after a long rejection");
    v("recovery_time_s", recovery_time_s, "decay time of the recovery boost, s");
    acc.visit(v);
    gate.visit(v);
    rest.visit(v);
    mag.visit(v);
    uncertainty.visit(v);
  }
};

// Accelerometer weight from how far |a| departs from g: 1 inside `full`, falling
// linearly to 0 at `zero` (both as fractions of g).
template <typename S>
S accelNormWeight(S acc_norm, S gravity, S full, S zero) {
  const S dev = sm::fabs(acc_norm - gravity) / gravity;
  if (dev <= full) return S(1);
  if (dev >= zero || !(zero > full)) return S(0);
  return (zero - dev) / (zero - full);
}

template <typename S>
class Mahony {
 public:
  using Scalar = S;
  using Params = MahonyParams<S>;
  struct State {
    Quat<S> q_nwu;              // sensor-to-NWU orientation
    Vec3<S> integral;           // Ki * integral(e): the negated gyro bias, rad/s
    S acc_weight = S(1);        // accelerometer weight of the last step
    S rejected_time_s = S(0);   // how long the accelerometer has been rejected
    S boost_remaining_s = S(0); // recovery boost time left
    S time_since_mag_s = S(0);  // gyro time since the last magnetometer reading
    S last_gyr2 = S(0);         // |gyro|^2 of the last step (updateMag's gains and motion test)
    bool initialised = false;
    bool heading_aligned = false;
  };

  explicit Mahony(const Params& p = Params()) : p_(p) { lim_.design(p_.gate); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    lim_.design(p_.gate);
    c_.dt = S(-1);
  }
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

  // One gyro + accelerometer step (6D, or 9D with updateMag as readings arrive).
  void update(const S* gyr, const S* acc, S dt) { step(gyr, acc, nullptr, dt); }
  // Thesis's combined step: accelerometer and magnetometer errors summed (eq. 3.15).
  void update(const S* gyr, const S* acc, const S* mag, S dt) { step(gyr, acc, mag, dt); }
  // An asynchronous magnetometer reading: its error is applied at once, weighted by the
  // gyro time elapsed since the previous reading.
  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    if (!s_.heading_aligned) {
      alignHeading(Vec3<S>::fromArray(mag));
      return;
    }
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.gate.max_dt_s) dt = p_.gate.max_dt_s;
    const Vec3<S> v = s_.q_nwu.rotateInverse(Vec3<S>(0, 0, 1));
    const Vec3<S> e = magnetometerError(Vec3<S>::fromArray(mag), v, dt, s_.last_gyr2);
    if (!(dt > S(0))) return;
    const S k = (fastRotation(s_.last_gyr2) ? p_.fast_rotation_factor : S(1)) * p_.mag_gain_factor;
    // The integral (eq. 3.17) and the proportional correction, q <- q exp(kp e dt).
    s_.integral += e * (p_.ki * k * dt);
    clampIntegral();
    s_.q_nwu = (s_.q_nwu * Quat<S>::fromRotationVectorFast(e * (p_.kp * k * dt))).normalized();
  }

  Quat<S> quaternion() const { return enuFromNwu(s_.q_nwu); }
  Vec3<S> gyroBias() const { return -s_.integral; }
  S tiltStd() const { return unc_.tiltStd(p_.uncertainty); }
  S headingStd() const { return unc_.headingStd(p_.uncertainty); }
  bool initialised() const { return s_.initialised; }
  bool atRest() const { return rest_.atRest(p_.rest); }
  bool magDisturbed() const { return mag_mon_.disturbed(); }
  const State& state() const { return s_; }

 private:
  // The constants of one time step, designed when dt changes by more than 1 % or the
  // parameters are set.
  struct Coefficients {
    S dt = S(-1);
    S k_rest = S(0);
    AccelPreprocessorCoefficients<S> pre;
    RestCoefficients<S> rest;
  };

  void step(const S* gyr_in, const S* acc_in, const S* mag_in, S dt) {
    // Input gate: a usable time step and gyro reading (input_gate.h).
    const Vec3<S> g = Vec3<S>::fromArray(gyr_in);
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.gate.max_dt_s, c_.dt, lim_, g, &g2, &new_step)) return;
    const Vec3<S> acc_raw = Vec3<S>::fromArray(acc_in);
    const bool acc_ok = lim_.accOk(acc_raw.squaredNorm());
    const bool mag_ok = validMag(mag_in);
    // Aligned start from the first valid accelerometer (+ magnetometer) reading.
    if (!s_.initialised) {
      if (acc_ok) initialise(g2, acc_raw, mag_ok ? mag_in : nullptr);
      return;
    }
    if (new_step) updateCoefficients(dt);
    s_.last_gyr2 = g2;
    s_.time_since_mag_s += dt;
    unc_.advance(dt);
    const Quat<S>& q = s_.q_nwu;

    // Eq. 3.14: gravity (up) seen from the sensor.
    const Vec3<S> v = q.rotateInverse(Vec3<S>(0, 0, 1));

    // Eq. 3.15, magnetometer part (eqs. 3.12, 3.13 inside), over the time since the last
    // reading; the first reading of a filter started without one turns it to the field.
    Vec3<S> e;
    if (mag_ok) {
      const Vec3<S> m = Vec3<S>::fromArray(mag_in);
      if (!s_.heading_aligned) {
        alignHeading(m);
      } else {
        const S dt_m = s_.time_since_mag_s;
        s_.time_since_mag_s = S(0);
        e = magnetometerError(m, v, dt_m, g2) * p_.mag_gain_factor;
      }
    }

    // Eq. 3.15, accelerometer part, e_a = (a / |a|) x v, weighted by the trust in it.
    S w_a = S(0);
    bool gentle = false;
    if (acc_ok) {
      // Lever-arm and coordinated-turn acceleration removed (accel_preprocessor.h).
      S trust = S(1);
      const Vec3<S> a = pre_.apply(p_.acc, c_.pre, g, acc_raw, v, dt, &trust);
      const bool resting = rest_.update(c_.rest, g, a, dt);
      const S n = a.norm();
      if (n > S(1e-3)) {
        // Accelerometer weight: falls as |a| departs from g (shocks).
        const S grav = p_.acc.gravity_mps2;
        w_a = accelNormWeight(n, grav, p_.acc_full_weight_band, p_.acc_zero_weight_band) * trust;
        e += (a * (S(1) / n)).cross(v) * w_a;
        // Anti-windup, conditional integration: only while the motion is gentle.
        gentle = g2 < p_.integral_max_rate_rad_s * p_.integral_max_rate_rad_s &&
                 sm::fabs(n - grav) < p_.integral_acc_band * grav;
      }
      // Rest: the gyro reads its bias, so the integral (= -bias) follows it directly.
      if (resting) {
        s_.integral += (-rest_.gyrLowPass() - s_.integral) * c_.k_rest;
        clampIntegral();
      }
    }
    s_.acc_weight = w_a;
    unc_.accWeight(dt, w_a);

    // Gains: larger during fast rotation, kp boosted for a while after a long rejection.
    const bool fast = fastRotation(g2);
    const S ki = fast ? p_.ki * p_.fast_rotation_factor : p_.ki;
    const S kp = (fast ? p_.kp * p_.fast_rotation_factor : p_.kp) * recoveryBoost(w_a, dt);

    // Eq. 3.17: the integral, bounded (anti-windup).
    if (gentle) {
      s_.integral += e * (ki * dt);
      clampIntegral();
    }
    // Eq. 3.16: the corrected rate.
    const Vec3<S> omega = g + e * kp + s_.integral;
    // Eq. 3.18: q' = q + dt/2 q (0, omega'), then normalised.
    const Quat<S> q_dot = q * Quat<S>::pure(omega) * S(0.5);
    s_.q_nwu = (q + q_dot * dt).normalized();
  }

  void initialise(S g2, const Vec3<S>& a, const S* mag_in) {
    const Vec3<S> m = mag_in != nullptr ? Vec3<S>::fromArray(mag_in) : Vec3<S>();
    Quat<S> q_enu;
    quatFromAccMag(a, mag_in != nullptr ? &m : nullptr, &q_enu);
    s_.q_nwu = nwuFromEnu(q_enu);
    s_.initialised = true;
    s_.last_gyr2 = g2;
    if (mag_in != nullptr) learnField(m);
  }

  // Eqs. 3.12, 3.13 and the magnetometer part of 3.15, e_m = m x w, for the reading m_raw
  // taken dt after the previous one; heading-only, it is e_m's component about the
  // vertical v; zero while the monitor rejects the reading.
  Vec3<S> magnetometerError(const Vec3<S>& m_raw, const Vec3<S>& v, S dt, S gyr2) {
    const Quat<S>& q = s_.q_nwu;
    const S n = m_raw.norm();
    const Vec3<S> m = m_raw * (S(1) / n);
    // Eq. 3.12: the field in the earth frame and its reference (north, up) components.
    const Vec3<S> h = q.rotate(m);
    // Rejection: the norm or dip (h_z) departs from the learned field.
    const bool moving = gyr2 > p_.mag.mag_new_field_min_rate_rad_s * p_.mag.mag_new_field_min_rate_rad_s;
    const S f = mag_mon_.update(p_.mag, n, h.z, dt, moving);
    if (!(f > S(0))) return Vec3<S>();
    unc_.magAccepted();
    const Vec3<S> b(sm::sqrt(h.x * h.x + h.y * h.y), S(0), h.z);
    // Eq. 3.13: the reference field seen from the sensor.
    const Vec3<S> w = q.rotateInverse(b);
    // Eq. 3.15, magnetometer part.
    Vec3<S> e_m = m.cross(w);
    // Heading only: a magnet cannot tilt the estimate.
    if (p_.mag_heading_only) e_m = v * e_m.dot(v);
    return e_m * f;
  }

  // The first usable magnetometer reading of a filter started without one: turn about
  // the vertical to the magnetic heading at once instead of converging for seconds.
  void alignHeading(const Vec3<S>& m) {
    const Quat<S> q_enu = quaternion();
    const Vec3<S> me = q_enu.rotate(m);
    if (!(me.x * me.x + me.y * me.y > S(0))) return;
    s_.q_nwu = nwuFromEnu((Quat<S>::aboutZ(sm::atan2(me.x, me.y)) * q_enu).normalized());
    s_.time_since_mag_s = S(0);
    learnField(m);
  }
  // An aligned heading: the monitor learns the field from this reading.
  void learnField(const Vec3<S>& m) {
    s_.heading_aligned = true;
    const Vec3<S> h = s_.q_nwu.rotate(m.normalized());
    mag_mon_.update(p_.mag, m.norm(), h.z, S(0), false);
    unc_.magAccepted();
  }

  bool fastRotation(S gyr2) const {
    const S t = p_.fast_rotation_threshold_rad_s;
    return t > S(0) && gyr2 > t * t;
  }

  // Quick recovery: after the accelerometer was rejected (weight < 0.5) for longer than
  // recovery_trigger_s, kp is multiplied by a factor decaying from recovery_factor to 1
  // over recovery_time_s.
  S recoveryBoost(S w_a, S dt) {
    if (w_a < S(0.5)) {
      s_.rejected_time_s += dt;
    } else {
      if (s_.rejected_time_s > p_.recovery_trigger_s) s_.boost_remaining_s = p_.recovery_time_s;
      s_.rejected_time_s = S(0);
    }
    if (!(s_.boost_remaining_s > S(0))) return S(1);
    const S boost = S(1) + (p_.recovery_factor - S(1)) * (s_.boost_remaining_s / p_.recovery_time_s);
    s_.boost_remaining_s -= dt;
    return boost;
  }

  void updateCoefficients(S dt) {
    c_.dt = dt;
    c_.k_rest = lowPassGain(p_.rest_bias_tau_s, dt);
    pre_.design(&c_.pre, p_.acc, dt);
    c_.rest.design(p_.rest, p_.acc.gravity_mps2, dt);
  }

  // Anti-windup: each axis within integral_limit_rad_s; a non-finite integral restarts.
  void clampIntegral() {
    const S l = p_.integral_limit_rad_s;
    s_.integral.x = clampValue(s_.integral.x, -l, l);
    s_.integral.y = clampValue(s_.integral.y, -l, l);
    s_.integral.z = clampValue(s_.integral.z, -l, l);
    if (!s_.integral.isFinite()) s_.integral = Vec3<S>();
  }

  Params p_;
  State s_;
  InputLimits<S> lim_;
  AccelPreprocessor<S> pre_;
  RestDetector<S> rest_;
  MagFieldMonitor<S> mag_mon_;
  UncertaintyTracker<S> unc_;
  Coefficients c_;
};

}  // namespace orientation
}  // namespace imu_fusion
