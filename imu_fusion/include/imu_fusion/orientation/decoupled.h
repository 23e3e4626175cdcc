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
// while its norm or dip departs from the learned field (mag_field_monitor.h).
//
// Gyro bias: whatever tilt correction keeps being applied is drift, i.e.
// bias seen from the sensor frame; the bias follows it with time constant bias_tau_s
// (slow, motion makes the signal noisy). At rest the gyro reads its bias directly, so
// the bias follows the low-passed resting gyro with rest_bias_tau_s.
//
// Tilt hold: while the sensor only turns about the vertical (a board turned on a table, a
// vehicle yawing on level ground) its tilt does not change, so the gyro's rate
// perpendicular to the vertical is then gyro error: misalignment and cross-axis
// sensitivity (1-3 % of the rate about the vertical for MEMS gyros) plus residual bias.
// Integrated, that error cones gravity in I and the 3 s low-pass follows it only slowly
// (measured: 1-1.5 deg on phidgets_imu_upside_down.bag, 1 % of its turns). While
// TiltRestDetector (below) says the sensor is not tilting, each sample's perpendicular
// rate is shrunk by at most that error bound (a soft dead band): a slow real tilt inside
// the bound is left to the accelerometer, a fast one passes (less the bound) at once.
//
// Low-pass damping: the second-order low-pass follows a drifting gravity direction (a
// ramp: gyro errors during rotation) with a lag of 2 zeta / wc while attenuating what
// lies above wc by (wc/w)^2 whatever zeta. The default stays Butterworth's 0.707: 0.5
// cuts that lag by 30 % (BROAD inclination 0.722 -> 0.697 deg) but lets a sustained
// linear acceleration (an aircraft's take-off run, a climb) tilt the estimate sooner
// (virtual flight: pitch RMSE 4.29 -> 4.92 deg, worst 13.8 -> 16.4 deg).
//
// Coordinated turns and the lever arm are handled by the shared AccelPreprocessor
// (accel_preprocessor.h); the accelerometer's trust factor slows the low-pass.
//
// Sample instant: the gyro step integrates each sample's rate over the whole step
// (rectangle rule), so q_gyr after the step is half a step ahead of the instant the
// sample's accelerometer and magnetometer readings belong to, whether the sensor
// reports point samples (the rectangle rule then runs half a step ahead of the
// trapezoid) or averages over the step (centred mid-step). The readings are therefore
// rotated by the orientation at the middle of the step, q_gyr * exp(theta/2) before
// the step (the strapdown velocity update's rotation compensation, C (1 + [theta/2 x])
// dv). Rotated by the orientation at the step's end, a reading is tilted by half a
// step's rotation, a tilt correlated with the motion that the low-pass averages into a
// bias. BROAD (5-8 rad/s at 286 Hz: 0.5-0.8 deg per half step): inclination 0.785 ->
// 0.722 deg, heading 2.15 -> 2.13 deg (the magnetometer's horizontal projection feels
// the same tilt, times tan(dip)); the output's timing is unchanged.
//
// The update, step by step:
//   1. w = omega - b, less the tilt hold's dead band     the bias-corrected rate
//   2. q_gyr <- q_gyr exp(w dt / 2) exp(w dt / 2)       strapdown integration into I; the
//      first half step ends at the readings' instant (mid)
//   3. a <- a - lever arm - turn terms                   accel_preprocessor.h; rest detection
//   4. y <- lowpass(mid a mid*)                          gravity in I
//   5. q_tilt <- shortest arc(q_tilt y -> z) q_tilt     tilt correction
//   6. b <- b - q_tg* (2 corr.xyz) q_tg / bias_tau_s     persistent correction = drift (bias)
//   7. b <- lowpass(resting gyro)                        bias at rest
// and per magnetometer reading:
//   8. err = angle of qz(delta) q_tg mid_half* m from north, delta += k err  (heading)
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
  // Damping ratio zeta of the accelerometer's second-order low-pass (0.707 = Butterworth).
  S tau_acc_damping = S(0.70710678);
  // Tilt hold: the sensor counts as not tilting while its low-passed gyro rate
  // perpendicular to the estimated vertical stays below the bound
  // sqrt(tilt_hold_rate_rad_s^2 + (tilt_hold_cross_axis * rate about the vertical)^2)
  // and the accelerometer's low-pass (tau_acc_s) stays within rest_acc_threshold_mps2
  // of g, for rest_min_time_s (the rates low-passed with rest_filter_tau_s). This floor:
  // above a learned bias's residual, below any deliberate tilt (0.6 deg/s), rad/s;
  // 0 disables the hold.
  S tilt_hold_rate_rad_s = S(0.01);
  // The gyro's relative error perpendicular to a rotation (misalignment + cross-axis
  // sensitivity; MEMS data sheets: 1-3 %).
  S tilt_hold_cross_axis = S(0.05);

  GateParams<S> gate;
  AccelParams<S> acc;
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
    v("tau_acc_damping", tau_acc_damping, "damping ratio of the accelerometer low-pass (0.707 Butterworth)");
    v("tilt_hold_rate_rad_s", tilt_hold_rate_rad_s,
      "tilt hold: perpendicular gyro rate below which the sensor counts as not tilting, rad/s (0 off)");
    v("tilt_hold_cross_axis", tilt_hold_cross_axis,
      "tilt hold: gyro cross-axis error, fraction of the rate about the vertical");
    acc.visit(v);
    gate.visit(v);
    rest.visit(v);
    mag.visit(v);
    uncertainty.visit(v);
  }
};

// "Not tilting": the sensor may turn about the vertical but its tilt stays. Inputs: the
// bias-corrected gyro's rate about the estimated vertical (par) and its part
// perpendicular to it (perp), and |a|^2 of the low-passed specific force. Unlike
// RestDetector the conditions are on low-passed quantities (the mean perpendicular
// rate against its error bound; the accelerometer's mean near g: no sustained
// acceleration), so the vibration of a hand turning a board does not reset the timer at
// every sample. Squared comparisons only (no square root).
template <typename S>
class TiltRestDetector {
 public:
  void reset() { initialised_ = false; time_s_ = S(0); }
  // rate2 = tilt_hold_rate_rad_s^2, cross2 = tilt_hold_cross_axis^2; c: the rest
  // detector's coefficients (low-pass gain, |a| band, minimum time).
  // acc_lp2: |a|^2 of the low-passed specific force (the filter keeps it from its tilt
  // correction, where it is |v|^2).
  bool update(const RestCoefficients<S>& c, S rate2, S cross2, S gyr_par, const Vec3<S>& gyr_perp,
              S acc_lp2, S dt) {
    if (!initialised_) {
      perp_lp_ = gyr_perp;
      par_lp_ = gyr_par;
      initialised_ = true;
    }
    perp_lp_ += (gyr_perp - perp_lp_) * c.k;
    par_lp_ += (gyr_par - par_lp_) * c.k;
    // The noise floor and the cross-axis error added in quadrature.
    bool still = perp_lp_.squaredNorm() < rate2 + cross2 * par_lp_ * par_lp_;
    if (still) still = acc_lp2 > c.norm_lo2 && acc_lp2 < c.norm_hi2;
    // Counts up to the minimum time only (bounded however long the hold); NaN: not still.
    if (!still) time_s_ = S(0);
    else if (time_s_ < c.min_time_s) time_s_ += dt;
    return still && time_s_ >= c.min_time_s;
  }

 private:
  bool initialised_ = false;
  Vec3<S> perp_lp_;
  S par_lp_ = S(0), time_s_ = S(0);
};

template <typename S>
class Decoupled {
 public:
  using Scalar = S;
  using Params = DecoupledParams<S>;
  struct State {
    Quat<S> q_gyr;          // sensor -> almost-inertial frame I
    Quat<S> q_tilt;         // I -> tilt-corrected frame E'
    Quat<S> q_tg;           // q_tilt * q_gyr (sensor -> E') as of the end of the last update
    Quat<S> heading;        // E' -> ENU: the rotation by delta about z, w >= 0
    // Half of the last gyro step, exp(w dt / 2): q_tg * conj(half_step) is the
    // orientation at the middle of that step, the instant of its readings.
    Quat<S> half_step;
    LowPass2Vec3<S> acc_lp_i;  // low-passed specific force in I, m/s^2
    S acc_lp2 = S(0);          // |acc_lp_i.y|^2 at the last accelerometer step (tilt hold)
    Vec3<S> bias;              // gyro bias estimate, rad/s
    S last_gyr2 = S(0);        // |gyro|^2 of the last update (magnetometer monitor's motion test)
    // The estimated vertical in the sensor frame at the last accelerometer step, and
    // whether the sensor counted as not tilting then (tilt hold).
    Vec3<S> up_body = Vec3<S>(0, 0, 1);
    bool tilt_hold = false;
    S time_since_mag_s = S(0);
    // Start-up: during the first tau_acc_s the accelerometer is averaged (a running mean
    // instead of the low-pass), so that the tilt is accurate within a fraction of a
    // second instead of inheriting the noise of the first sample for seconds.
    S startup_time_s = S(0);
    S startup_count = S(0);
    bool initialised = false;
    bool heading_aligned = false;
  };

  explicit Decoupled(const Params& p = Params()) : p_(p) { lim_.design(p_.gate); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    lim_.design(p_.gate);
    c_.dt = S(-1);
    cm_.dt = S(-1);
  }
  const Params& params() const { return p_; }
  void reset() {
    s_ = State();
    c_ = Coefficients();
    cm_ = MagCoefficients();
    pre_.reset();
    rest_.reset();
    tilt_rest_.reset();
    mag_mon_.reset();
    unc_.reset();
  }
  void setForwardSpeed(S speed_mps) { pre_.setForwardSpeed(speed_mps); }

  void update(const S* gyr, const S* acc, S dt) {
    // Input gate: a usable time step and gyro reading (input_gate.h).
    const Vec3<S> g = Vec3<S>::fromArray(gyr);
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.gate.max_dt_s, c_.dt, lim_, g, &g2, &new_step)) return;
    const Vec3<S> acc_raw = Vec3<S>::fromArray(acc);
    const bool acc_ok = lim_.accOk(acc_raw.squaredNorm());
    if (!s_.initialised) {
      if (acc_ok) initialise(g2, acc_raw, dt);
      return;
    }
    if (new_step) updateCoefficients(dt);
    s_.last_gyr2 = g2;
    s_.time_since_mag_s += dt;

    // 1. The bias-corrected rate, less the tilt hold's dead band while not tilting.
    S g_par = S(0);
    Vec3<S> g_perp;
    const Vec3<S> w = holdTilt(g - s_.bias, &g_par, &g_perp);
    // 2. Strapdown integration into I in two half steps; the first ends at mid, the
    //    orientation at the instant of the readings (header).
    const Quat<S> half = Quat<S>::fromRotationVectorFast(w * (S(0.5) * dt));
    const Quat<S> mid = s_.q_gyr * half;
    s_.half_step = half;
    s_.q_gyr = (mid * half).normalized();
    if (!acc_ok) {
      gyroOnly(dt);
      return;
    }

    // 3. Accelerometer: lever arm and turn terms removed; rest and tilt-hold detection.
    const Quat<S> q_tg = s_.q_tilt * s_.q_gyr;
    const Vec3<S> up_body = q_tg.rotateInverse(Vec3<S>(0, 0, 1));
    S trust = S(1);
    const Vec3<S> a = pre_.apply(p_.acc, c_.pre, g, acc_raw, up_body, dt, &trust);
    const bool resting = rest_.update(c_.rest, g, a, dt);
    detectTiltHold(g_par, g_perp, up_body, dt);

    // 4. Gravity in I: the reading rotated by the orientation at its instant, low-passed.
    //    No gating by |a| (dropping readings far from g would bias the average); a trust
    //    below 1 (turning without a known speed) pulls the input towards the output.
    lowPassGravity(mid.rotate(a), trust, dt);

    // 5. Tilt correction: turn the filtered gravity direction v (in E') onto the vertical.
    const Vec3<S> v = s_.q_tilt.rotate(s_.acc_lp_i.y);
    const S n2 = v.squaredNorm();
    if (n2 > S(0) && n2 <= sm::largest<S>()) {
      const Quat<S> corr = quatFromTwoVectors(v * (S(1) / sm::sqrt(n2)), Vec3<S>(0, 0, 1));
      s_.q_tilt = (corr * s_.q_tilt).normalized();
      // 6. A persistent correction is drift: the bias follows the correction's (small)
      //    rotation vector 2 corr.xyz, seen from the sensor, with time constant bias_tau_s.
      if (c_.inv_bias_tau > S(0) && !resting)
        s_.bias -= q_tg.rotateInverse(corr.vec() * S(2)) * c_.inv_bias_tau;
    }
    s_.q_tg = s_.q_tilt * s_.q_gyr;
    // 7. At rest the gyro reads its bias: the bias follows the low-passed resting gyro.
    if (resting) s_.bias += (rest_.gyrLowPass() - s_.bias) * c_.k_rest;
    clampBias();
    unc_.step(dt, trust);
  }

  void updateMag(const S* mag) {
    if (!s_.initialised || !validMag(mag)) return;
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    const S n = m.norm();
    // The reading in E' at its instant, the middle of the last gyro step (as the
    // accelerometer's, header).
    const Vec3<S> me = (s_.q_tg * s_.half_step.conjugate()).rotate(m);
    if (!(me.x * me.x + me.y * me.y > S(1e-6) * n * n)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.gate.max_dt_s) dt = p_.gate.max_dt_s;
    if (!s_.heading_aligned) {
      // The first reading: its heading becomes the correction at once.
      s_.heading = Quat<S>::aboutZ(sm::atan2(me.x, me.y));
      if (s_.heading.w < S(0)) s_.heading = s_.heading * S(-1);
      s_.heading_aligned = true;
      mag_mon_.update(p_.mag, n, me.z / n, S(0), false);
      unc_.magAccepted();
      return;
    }
    // Rejection: the norm or dip departs from the learned field (mag_field_monitor.h).
    const S f = mag_mon_.update(p_.mag, n, me.z / n, dt, s_.last_gyr2 > movingRate2());
    if (!(f > S(0))) return;
    unc_.magAccepted();
    // 8. The heading error: the reading's angle from north once turned by the current
    //    heading correction, err = wrap(measured - delta); delta follows it as a
    //    first-order low-pass with time constant tau_mag_s (tau_mag_s / f after a long
    //    rejection). Not fed into the bias: magnetometer heading errors (calibration,
    //    field gradients) are larger than what a gyro bias drifts.
    const Vec3<S> m_enu = s_.heading.rotate(me);
    const S err = sm::atan2(m_enu.x, m_enu.y);
    const S k = f == S(1) ? headingGain(dt) : lowPassGain(p_.tau_mag_s / f, dt);
    s_.heading = (Quat<S>::fromRotationVectorFast(Vec3<S>(0, 0, err * k)) * s_.heading).normalized();
    if (s_.heading.w < S(0)) s_.heading = s_.heading * S(-1);  // delta back into [-pi, pi]
  }

  void update(const S* gyr, const S* acc, const S* mag, S dt) {
    update(gyr, acc, dt);
    updateMag(mag);
  }

  // (heading about z) * q_tilt * q_gyr.
  Quat<S> quaternion() const { return s_.heading * s_.q_tg; }
  // The heading correction delta (E' -> ENU about z), rad.
  S headingCorrectionRad() const { return S(2) * sm::atan2(s_.heading.z, s_.heading.w); }
  Vec3<S> gyroBias() const { return s_.bias; }
  S tiltStd() const { return unc_.tiltStd(p_.uncertainty); }
  S headingStd() const { return unc_.headingStd(p_.uncertainty); }
  bool initialised() const { return s_.initialised; }
  bool atRest() const { return rest_.atRest(p_.rest); }
  // True while the sensor counts as not tilting (tilt hold active).
  bool tiltHold() const { return s_.tilt_hold; }
  bool magDisturbed() const { return mag_mon_.disturbed(); }
  const State& state() const { return s_; }

 private:
  // The constants of one time step, designed when dt changes by more than 1 % or the
  // parameters are set.
  struct Coefficients {
    S dt = S(-1);
    LowPass2Coefficients<S> acc_lp;
    S k_rest = S(0);
    S hold_rate2 = S(0), hold_cross2 = S(0);  // tilt hold bounds squared; rate2 0 = off
    S inv_bias_tau = S(0);  // 1 / bias_tau_s, 0 when bias learning in motion is off
    AccelPreprocessorCoefficients<S> pre;
    RestCoefficients<S> rest;
  };
  // The heading correction's gain for the magnetometer interval (its own step).
  struct MagCoefficients {
    S dt = S(-1), k = S(0);
  };

  void initialise(S g2, const Vec3<S>& a, S dt) {
    Quat<S> q;
    quatFromAccMag(a, static_cast<const Vec3<S>*>(nullptr), &q);
    s_.q_gyr = Quat<S>();
    s_.q_tilt = q;
    s_.q_tg = q;
    s_.up_body = q.rotateInverse(Vec3<S>(0, 0, 1));
    updateCoefficients(dt);
    s_.acc_lp_i.init(a);
    s_.acc_lp2 = a.squaredNorm();
    s_.last_gyr2 = g2;
    s_.initialised = true;
  }

  // Tilt hold: while the sensor is not tilting, the rate perpendicular to the vertical
  // (estimated at the last accelerometer step) is gyro error, so it is shrunk by its
  // error bound (to zero within it). g_par and g_perp: the rate about the vertical and
  // the rest, for the detector.
  Vec3<S> holdTilt(const Vec3<S>& w, S* g_par, Vec3<S>* g_perp) const {
    if (!(c_.hold_rate2 > S(0))) return w;
    *g_par = w.dot(s_.up_body);
    *g_perp = w - s_.up_body * *g_par;
    if (!s_.tilt_hold) return w;
    const S n2 = g_perp->squaredNorm(), b2 = c_.hold_rate2 + c_.hold_cross2 * *g_par * *g_par;
    if (n2 <= b2) return s_.up_body * *g_par;
    return w - *g_perp * sm::sqrt(b2 / n2);
  }
  void detectTiltHold(S g_par, const Vec3<S>& g_perp, const Vec3<S>& up_body, S dt) {
    if (!(c_.hold_rate2 > S(0))) {
      s_.tilt_hold = false;
      return;
    }
    s_.tilt_hold = tilt_rest_.update(c_.rest, c_.hold_rate2, c_.hold_cross2, g_par, g_perp, s_.acc_lp2, dt);
    s_.up_body = up_body;
  }

  // Gravity in I: the second-order low-pass of the specific force a_i (after a running
  // mean during the start-up), restarted from a_i should it ever become non-finite.
  void lowPassGravity(Vec3<S> a_i, S trust, S dt) {
    LowPass2Vec3<S>& lp = s_.acc_lp_i;
    if (trust < S(1)) a_i = lp.y + (a_i - lp.y) * trust;
    if (s_.startup_time_s < p_.tau_acc_s) {
      s_.startup_time_s += dt;
      s_.startup_count += S(1);
      lp.init(lp.y + (a_i - lp.y) * (S(1) / (s_.startup_count + S(1))));
    } else {
      lp.step(c_.acc_lp, a_i);
    }
    if (!lp.isFinite()) lp.init(a_i);
    s_.acc_lp2 = lp.y.squaredNorm();
  }

  // No accelerometer (clipped, invalid): the gyro step only; nothing confirms the hold any more.
  void gyroOnly(S dt) {
    s_.tilt_hold = false;
    tilt_rest_.reset();
    s_.q_tg = s_.q_tilt * s_.q_gyr;
    unc_.step(dt, S(0));
  }

  void updateCoefficients(S dt) {
    c_.dt = dt;
    const S zeta = p_.tau_acc_damping > S(0) ? p_.tau_acc_damping : S(0.70710678118654752440);
    c_.acc_lp.design(p_.tau_acc_s, dt, zeta);
    c_.hold_rate2 = p_.tilt_hold_rate_rad_s > S(0) ? p_.tilt_hold_rate_rad_s * p_.tilt_hold_rate_rad_s : S(0);
    c_.hold_cross2 = p_.tilt_hold_cross_axis * p_.tilt_hold_cross_axis;
    c_.k_rest = lowPassGain(p_.rest_bias_tau_s, dt);
    c_.inv_bias_tau = p_.bias_tau_s > S(0) ? S(1) / p_.bias_tau_s : S(0);
    pre_.design(&c_.pre, p_.acc, dt);
    c_.rest.design(p_.rest, p_.acc.gravity_mps2, dt);
  }
  S headingGain(S dt) {
    if (!sameStep(dt, cm_.dt)) {
      cm_.dt = dt;
      cm_.k = lowPassGain(p_.tau_mag_s, dt);
    }
    return cm_.k;
  }
  S movingRate2() const {
    const S r = p_.mag.mag_new_field_min_rate_rad_s;
    return r * r;
  }

  // Each axis within bias_limit_rad_s; a non-finite bias restarts from zero.
  void clampBias() {
    const S l = p_.bias_limit_rad_s;
    s_.bias.x = clampValue(s_.bias.x, -l, l);
    s_.bias.y = clampValue(s_.bias.y, -l, l);
    s_.bias.z = clampValue(s_.bias.z, -l, l);
    if (!s_.bias.isFinite()) s_.bias = Vec3<S>();
  }

  Params p_;
  State s_;
  InputLimits<S> lim_;
  Coefficients c_;
  AccelPreprocessor<S> pre_;
  RestDetector<S> rest_;
  TiltRestDetector<S> tilt_rest_;
  MagFieldMonitor<S> mag_mon_;
  UncertaintyTracker<S> unc_;
  MagCoefficients cm_;
};

}  // namespace orientation
}  // namespace imu_fusion
