// Building blocks shared by every orientation filter of the portable core:
//   - AccelPreprocessor: removes the rigid-body acceleration of the accelerometer's
//     offset from the gyroscope (lever arm, omega x (omega x r) + omegadot x r) and the
//     centripetal acceleration of a coordinated turn (omega x v, v along body x) when a
//     forward speed is known; without one it lowers the accelerometer's trust while the
//     vehicle keeps turning about the vertical.
//   - RestDetector: decides when the sensor lies still (gyro and accelerometer steady),
//     which lets filters learn the gyroscope bias quickly.
//   - MagFieldMonitor: learns the undisturbed field's norm and dip angle and says when a
//     magnetometer reading departs from it (a magnet, steel), accepting a new field
//     after it stayed consistent for long enough.
//   - InputGuard: rejects NaN/Inf/zero-length vectors and unusable time steps.
//
// Speed: every coefficient that depends only on the parameters and the time step (the
// exp() of a low-pass gain, squared thresholds) lives in a *Coefficients struct that the
// filters design once per time step change (> 1 % jitter) or parameter change; the
// per-sample path then has no exp(), and compares squared norms instead of taking square
// roots where only a comparison is needed. The step(coefficients, ...) overloads are the
// filters' hot path; the older signatures (used by the AHRS node and the tests) keep
// working on a coefficient cache of their own.
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/quaternion.h"

namespace imu_fusion {
namespace orientation {

// 1 - exp(-dt/tau): the gain of a first-order low-pass with time constant tau for a
// step dt; tau <= 0 means "no filtering" (gain 1).
template <typename S>
S lowPassGain(S tau_s, S dt_s) {
  if (!(tau_s > S(0))) return S(1);
  if (!(dt_s > S(0))) return S(0);
  return S(1) - sm::exp(-dt_s / tau_s);
}

// Second-order low-pass of a 3-vector with Butterworth damping (zeta = 1/sqrt(2)),
// written as a state-variable filter: y'' = wc^2 (x - y) - sqrt(2) wc y', integrated
// semi-implicitly. The state is the output and its rate, so a float implementation
// keeps its precision even for cutoffs far below the sample rate (a direct-form biquad
// in float does not: its b0 ~ (wc dt)^2 vanishes against 1). The cutoff comes from a
// time constant, wc = sqrt(2) / tau, so it settles about as fast as a first-order
// low-pass of time constant tau but attenuates fast motion 40 dB per decade instead of 20.
template <typename S>
struct LowPass2Coefficients {
  S wc2_dt = S(0), damp_dt = S(0), dt = S(0);
  bool pass_through = true;
  void design(S tau_s, S dt_s) {
    pass_through = !(tau_s > S(0)) || !(dt_s > S(0));
    if (pass_through) return;
    S wc = S(1.41421356237) / tau_s;
    if (wc * dt_s > S(0.5)) wc = S(0.5) / dt_s;  // keep the integration stable
    wc2_dt = wc * wc * dt_s;
    damp_dt = S(1.41421356237) * wc * dt_s;
    dt = dt_s;
  }
};

template <typename S>
struct LowPass2Vec3 {
  Vec3<S> y, v;
  void init(const Vec3<S>& x) { y = x; v = Vec3<S>(); }
  const Vec3<S>& step(const LowPass2Coefficients<S>& c, const Vec3<S>& x) {
    if (c.pass_through) { y = x; v = Vec3<S>(); return y; }
    v += (x - y) * c.wc2_dt - v * c.damp_dt;
    y += v * c.dt;
    return y;
  }
  bool isFinite() const { return y.isFinite() && v.isFinite(); }
};

// lowPassGain with the exp() cached: recomputed only when tau changes or dt moves by
// more than 1 % (sample jitter), so the per-sample cost is a compare.
template <typename S>
struct CachedLowPassGain {
  S tau = S(-1), dt = S(-1), k = S(0);
  S get(S tau_s, S dt_s) {
    if (tau_s != tau || !(sm::fabs(dt_s - dt) <= S(0.01) * dt)) {
      tau = tau_s;
      dt = dt_s;
      k = lowPassGain(tau_s, dt_s);
    }
    return k;
  }
};

template <typename S>
bool finiteArray3(const S* v) {
  return v != nullptr && sm::isFinite(v[0]) && sm::isFinite(v[1]) && sm::isFinite(v[2]);
}

// True when dt_s is within 1 % of the step the coefficients were designed for (sample
// jitter); false for the "never designed" marker dt = -1 and for NaN.
template <typename S>
bool sameStep(S dt_s, S designed_dt_s) {
  return sm::fabs(dt_s - designed_dt_s) <= S(0.01) * designed_dt_s;
}

// Parameters every filter shares. Defaults describe the board of the thesis (table 2)
// and an RC aircraft; all are runtime-settable.
template <typename S>
struct CommonParams {
  // Position of the accelerometer relative to the gyroscope / rotation reference point,
  // sensor frame, metres (thesis table 2: 5, 3, 0 mm). 0,0,0 disables the correction.
  S lever_arm_x_m = S(0.005);
  S lever_arm_y_m = S(0.003);
  S lever_arm_z_m = S(0);
  // Time constant of the low-pass on the differentiated gyro used for omegadot, s.
  S angular_accel_tau_s = S(0.02);
  // Configured forward (air)speed along body x used for the coordinated-turn
  // compensation when no measured speed is given, m/s; 0 = unknown.
  S airspeed_mps = S(0);
  // A measured forward speed (setForwardSpeed) older than this is forgotten, s.
  S speed_timeout_s = S(2);
  // Without a known speed: the accelerometer's trust falls as threshold/|turn rate| once
  // the low-passed turn rate about the vertical exceeds this, rad/s (<= 0 disables).
  S turn_rate_threshold_rad_s = S(0);
  // Time constant of the turn-rate low-pass, s (a turn is sustained, a wiggle is not).
  S turn_rate_tau_s = S(2);
  // Readings beyond these are treated as invalid (a corrupted sample, not motion):
  // gyro rad/s (100 rad/s = 5700 deg/s), accelerometer m/s^2 (100 g).
  S max_gyro_rad_s = S(100);
  S max_acc_mps2 = S(1000);
  // Largest time step integrated in one update; longer steps are clamped, s.
  S max_dt_s = S(0.5);
  // Magnitude of gravity, m/s^2 (accelerometer input in m/s^2).
  S gravity_mps2 = S(9.81);

  template <class V>
  void visit(V&& v) {
    v("lever_arm_x_m", lever_arm_x_m, "accelerometer offset from the gyro, x, m");
    v("lever_arm_y_m", lever_arm_y_m, "accelerometer offset from the gyro, y, m");
    v("lever_arm_z_m", lever_arm_z_m, "accelerometer offset from the gyro, z, m");
    v("angular_accel_tau_s", angular_accel_tau_s, "low-pass of d(omega)/dt, s");
    v("airspeed_mps", airspeed_mps, "configured forward speed for turn compensation, m/s (0 unknown)");
    v("speed_timeout_s", speed_timeout_s, "measured forward speed expires after, s");
    v("turn_rate_threshold_rad_s", turn_rate_threshold_rad_s,
      "sustained turn rate above which the accelerometer is trusted less without a speed, rad/s");
    v("turn_rate_tau_s", turn_rate_tau_s, "turn-rate low-pass time constant, s");
    v("max_gyro_rad_s", max_gyro_rad_s, "gyro readings above this are invalid, rad/s");
    v("max_acc_mps2", max_acc_mps2, "accelerometer readings above this are invalid, m/s^2");
    v("max_dt_s", max_dt_s, "largest integrated time step, s");
    v("gravity_mps2", gravity_mps2, "gravity magnitude, m/s^2");
  }
};

// Validity of one reading: finite and below the plausibility limit (acc also non-zero).
// A NaN or Inf in any component makes the squared norm NaN or Inf, so one test of the
// squared norm checks all three components (NaN fails every comparison).
template <typename S>
bool validGyro(const CommonParams<S>& p, const S* g) {
  const S n2 = Vec3<S>::fromArray(g).squaredNorm();
  return n2 <= p.max_gyro_rad_s * p.max_gyro_rad_s && sm::isFinite(n2);
}
template <typename S>
bool validAcc(const CommonParams<S>& p, const S* a) {
  const S n2 = Vec3<S>::fromArray(a).squaredNorm();
  return n2 > S(1e-6) && n2 <= p.max_acc_mps2 * p.max_acc_mps2 && sm::isFinite(n2);
}
// Magnetometer: finite, non-zero, and not so large that squaring overflows float.
template <typename S>
bool validMag(const S* m) {
  if (m == nullptr) return false;
  const S n2 = Vec3<S>::fromArray(m).squaredNorm();
  return n2 > S(0) && n2 < S(1e30);
}

// Per-step constants of AccelPreprocessor.
template <typename S>
struct AccelPreprocessorCoefficients {
  S dt = S(-1), inv_dt = S(0), k_omega_dot = S(0), k_turn = S(0);
  S omega_dot_tau = S(-1), turn_tau = S(-1);
  // The lever arm and whether it is non-zero (no test of |r| per sample).
  Vec3<S> r;
  bool lever_active = false;
  void setLever(const CommonParams<S>& p) {
    r = Vec3<S>(p.lever_arm_x_m, p.lever_arm_y_m, p.lever_arm_z_m);
    lever_active = r.squaredNorm() > S(0);
  }
  void design(const CommonParams<S>& p, S dt_s) {
    setLever(p);
    dt = dt_s;
    inv_dt = S(1) / dt_s;
    omega_dot_tau = p.angular_accel_tau_s;
    turn_tau = p.turn_rate_tau_s;
    k_omega_dot = lowPassGain(p.angular_accel_tau_s, dt_s);
    k_turn = lowPassGain(p.turn_rate_tau_s, dt_s);
  }
  bool matches(const CommonParams<S>& p, S dt_s) const {
    return sameStep(dt_s, dt) && omega_dot_tau == p.angular_accel_tau_s && turn_tau == p.turn_rate_tau_s &&
           r.x == p.lever_arm_x_m && r.y == p.lever_arm_y_m && r.z == p.lever_arm_z_m;
  }
};

// Rigid-body and coordinated-turn acceleration removal. Keeps the previous gyro sample
// to differentiate; reset() forgets it.
template <typename S>
class AccelPreprocessor {
 public:
  void reset() {
    have_prev_ = false;
    omega_dot_ = Vec3<S>();
    turn_rate_lp_ = S(0);
    speed_age_s_ = S(1e9);
  }
  // Measured forward speed along body x (m/s); NaN/Inf ignored.
  void setForwardSpeed(S speed_mps) {
    if (!sm::isFinite(speed_mps)) return;
    speed_mps_ = speed_mps;
    speed_age_s_ = S(0);
  }
  // Returns the corrected specific force. `up_body` is the current estimate of the
  // earth's up axis in the sensor frame (for the turn rate). `trust` gets a factor in
  // (0, 1] by which the filter should scale its accelerometer gain.
  Vec3<S> apply(const CommonParams<S>& p, const Vec3<S>& gyr, const Vec3<S>& acc,
                const Vec3<S>& up_body, S dt, S* trust) {
    if (dt > S(0) && !own_.matches(p, dt)) own_.design(p, dt);
    else own_.setLever(p);  // (cheap) a dt <= 0 still removes the lever-arm terms
    return apply(p, own_, gyr, acc, up_body, dt, trust);
  }
  // The same with coefficients the filter designed for (about) this dt.
  Vec3<S> apply(const CommonParams<S>& p, const AccelPreprocessorCoefficients<S>& c, const Vec3<S>& gyr,
                const Vec3<S>& acc, const Vec3<S>& up_body, S dt, S* trust) {
    Vec3<S> a = acc;
    // Lever arm: a_meas = a_ref + omegadot x r + omega x (omega x r).
    // The filters design c whenever their parameters change, so c.r is p's lever arm.
    const Vec3<S>& r = c.r;
    if (c.lever_active) {
      if (have_prev_ && dt > S(0)) {
        // The exact step for the derivative (the cached 1/dt only when dt is that step).
        const S inv_dt = dt == c.dt ? c.inv_dt : S(1) / dt;
        const Vec3<S> raw = (gyr - prev_gyr_) * inv_dt;
        omega_dot_ += (raw - omega_dot_) * c.k_omega_dot;
        if (!omega_dot_.isFinite()) omega_dot_ = Vec3<S>();
      }
      a -= omega_dot_.cross(r) + gyr.cross(gyr.cross(r));
    }
    prev_gyr_ = gyr;
    have_prev_ = true;

    // Coordinated turn: body velocity v = (speed, 0, 0) roughly constant in the body
    // frame, so the inertial acceleration is omega x v, which the accelerometer sees.
    speed_age_s_ += dt;
    S speed = S(0);
    if (speed_age_s_ <= p.speed_timeout_s) speed = speed_mps_;
    else if (p.airspeed_mps > S(0)) speed = p.airspeed_mps;
    const S turn_rate = gyr.dot(up_body);
    turn_rate_lp_ += (turn_rate - turn_rate_lp_) * c.k_turn;
    *trust = S(1);
    if (speed > S(0)) {
      a -= gyr.cross(Vec3<S>(speed, 0, 0));
    } else if (p.turn_rate_threshold_rad_s > S(0)) {
      const S t = sm::fabs(turn_rate_lp_);
      if (t > p.turn_rate_threshold_rad_s) *trust = p.turn_rate_threshold_rad_s / t;
    }
    if (!a.isFinite()) a = acc;
    return a;
  }
  S turnRate() const { return turn_rate_lp_; }

 private:
  bool have_prev_ = false;
  Vec3<S> prev_gyr_;
  Vec3<S> omega_dot_;
  S turn_rate_lp_ = S(0);
  S speed_mps_ = S(0);
  S speed_age_s_ = S(1e9);
  AccelPreprocessorCoefficients<S> own_;  // for the signature without coefficients
};

template <typename S>
struct RestParams {
  // At rest the low-passed gyro stays below this and deviates from its low-pass by less
  // than it, rad/s (2 deg/s: above any MEMS bias worth learning at rest).
  S rest_gyro_threshold_rad_s = S(0.035);
  // Accelerometer deviation from its low-pass and from g allowed at rest, m/s^2.
  S rest_acc_threshold_mps2 = S(0.5);
  // Time the conditions must hold before the sensor counts as resting, s.
  S rest_min_time_s = S(1.5);
  // Low-pass time constant of the rest detector's signals, s.
  S rest_filter_tau_s = S(0.5);

  template <class V>
  void visit(V&& v) {
    v("rest_gyro_threshold_rad_s", rest_gyro_threshold_rad_s, "rest detection gyro threshold, rad/s");
    v("rest_acc_threshold_mps2", rest_acc_threshold_mps2, "rest detection accelerometer threshold, m/s^2");
    v("rest_min_time_s", rest_min_time_s, "conditions must hold this long to count as rest, s");
    v("rest_filter_tau_s", rest_filter_tau_s, "rest detector low-pass time constant, s");
  }
};

// Per-step constants of RestDetector: the low-pass gain and the thresholds squared, the
// test | |a| - g | < ta written as (g - ta)^2 < |a|^2 < (g + ta)^2 (no square root).
template <typename S>
struct RestCoefficients {
  S k = S(0), gyr2 = S(0), acc2 = S(0), norm_lo2 = S(0), norm_hi2 = S(0), min_time_s = S(0);
  // The deviation from the updated low-pass is (x - y_old)(1 - k), so its test
  // |x - y_new|^2 < thr^2 is |x - y_old|^2 < thr^2 / (1 - k)^2 (no second difference).
  S gyr2_pre = S(0), acc2_pre = S(0);
  void design(const RestParams<S>& p, S gravity, S dt_s) {
    k = lowPassGain(p.rest_filter_tau_s, dt_s);
    const S tg = p.rest_gyro_threshold_rad_s, ta = p.rest_acc_threshold_mps2;
    gyr2 = tg * tg;
    acc2 = ta * ta;
    setGain(k);
    const S lo = gravity - ta, hi = gravity + ta;
    norm_lo2 = lo > S(0) ? lo * lo : S(-1);
    norm_hi2 = hi > S(0) ? hi * hi : S(-1);
    min_time_s = p.rest_min_time_s;
  }
  // The low-pass gain and the thresholds that depend on it.
  void setGain(S k_new) {
    k = k_new;
    const S keep2 = (S(1) - k) * (S(1) - k);
    // k = 1 (no filtering): the deviation is 0 and passes any positive threshold.
    gyr2_pre = keep2 > S(0) ? gyr2 / keep2 : (gyr2 > S(0) ? S(HUGE_VAL) : S(0));
    acc2_pre = keep2 > S(0) ? acc2 / keep2 : (acc2 > S(0) ? S(HUGE_VAL) : S(0));
  }
};

template <typename S>
class RestDetector {
 public:
  void reset() { initialised_ = false; rest_time_s_ = S(0); }
  // Returns true while resting. gyr_lp() is the low-passed raw gyro (the bias at rest).
  bool update(const RestParams<S>& p, const Vec3<S>& gyr, const Vec3<S>& acc, S gravity, S dt) {
    const S k = gain_.get(p.rest_filter_tau_s, dt);
    own_.design(p, gravity, S(0));
    own_.setGain(k);
    return update(own_, gyr, acc, dt);
  }
  // The same with coefficients the filter designed for (about) this dt; `acc_norm2`, if
  // given, receives |acc|^2 (which the filters need too).
  IMU_FUSION_HOT_BLOCK bool update(const RestCoefficients<S>& c, const Vec3<S>& gyr, const Vec3<S>& acc, S dt,
                                    S* acc_norm2 = nullptr) {
    if (!initialised_) {
      gyr_lp_ = gyr;
      acc_lp_ = acc;
      initialised_ = true;
    }
    const Vec3<S> dg = gyr - gyr_lp_, da = acc - acc_lp_;
    gyr_lp_ += dg * c.k;
    acc_lp_ += da * c.k;
    const S a2 = acc.squaredNorm();
    if (acc_norm2 != nullptr) *acc_norm2 = a2;
    // All five conditions evaluated and combined without branches (while moving, which
    // of them fails first changes from sample to sample: a branch per condition would
    // be mispredicted).
    const bool still = (dg.squaredNorm() < c.gyr2_pre) & (gyr_lp_.squaredNorm() < c.gyr2) &
                       (da.squaredNorm() < c.acc2_pre) & (a2 > c.norm_lo2) & (a2 < c.norm_hi2);
    rest_time_s_ = still ? rest_time_s_ + dt : S(0);
    return rest_time_s_ >= c.min_time_s;
  }
  bool atRest(const RestParams<S>& p) const { return rest_time_s_ >= p.rest_min_time_s; }
  const Vec3<S>& gyrLowPass() const { return gyr_lp_; }

 private:
  bool initialised_ = false;
  Vec3<S> gyr_lp_, acc_lp_;
  S rest_time_s_ = S(0);
  CachedLowPassGain<S> gain_;  // for the signature without coefficients
  RestCoefficients<S> own_;
};

template <typename S>
struct MagRejectParams {
  // A reading whose norm departs from the learned norm by more than this fraction is
  // disturbed (0.1 = 10 %); <= 0 disables the magnetometer disturbance rejection.
  S mag_norm_threshold = S(0.1);
  // ... or whose dip angle departs from the learned dip by more than this, rad (10 deg).
  S mag_dip_threshold_rad = S(0.1745);
  // Readings are low-passed with this time constant before the comparison, so that
  // sensor noise (a few percent per sample) does not count as disturbance, s.
  S mag_current_tau_s = S(0.05);
  // Time constant with which the reference norm/dip follow undisturbed readings, s.
  S mag_ref_tau_s = S(20);
  // A disturbed but self-consistent field, seen during motion for this long, becomes the
  // new reference (a new place, not a passing magnet), s.
  S mag_new_field_time_s = S(20);
  // During the first this-many seconds a consistent new field is accepted after only
  // mag_new_field_first_time_s (the first reading may have been the odd one), s.
  S mag_startup_time_s = S(20);
  S mag_new_field_first_time_s = S(5);
  // Gyro rate above which the sensor counts as moving for the new-field test, rad/s.
  S mag_new_field_min_rate_rad_s = S(0.35);
  // A disturbance longer than this is corrected again, at a gain divided by
  // mag_rejection_factor, so that heading cannot drift without bound, s.
  S mag_max_rejection_time_s = S(60);
  S mag_rejection_factor = S(2);

  template <class V>
  void visit(V&& v) {
    v("mag_norm_threshold", mag_norm_threshold, "relative field-norm departure counted as disturbance");
    v("mag_dip_threshold_rad", mag_dip_threshold_rad, "dip-angle departure counted as disturbance, rad");
    v("mag_current_tau_s", mag_current_tau_s, "low-pass of readings before the disturbance test, s");
    v("mag_ref_tau_s", mag_ref_tau_s, "reference field learning time constant, s");
    v("mag_new_field_time_s", mag_new_field_time_s, "consistent new field accepted after, s");
    v("mag_startup_time_s", mag_startup_time_s, "start-up period with quicker new-field acceptance, s");
    v("mag_new_field_first_time_s", mag_new_field_first_time_s, "new-field acceptance time during start-up, s");
    v("mag_new_field_min_rate_rad_s", mag_new_field_min_rate_rad_s, "rate counted as motion for new-field test, rad/s");
    v("mag_max_rejection_time_s", mag_max_rejection_time_s, "longest rejection before correcting again, s");
    v("mag_rejection_factor", mag_rejection_factor, "gain divisor after the longest rejection");
  }
};

// Learns the field's norm and dip (as sin(dip), from the earth-frame vertical component)
// and classifies readings.
template <typename S>
class MagFieldMonitor {
 public:
  void reset() {
    have_ref_ = false;
    have_candidate_ = false;
    rejection_time_s_ = S(0);
    candidate_time_s_ = S(0);
    age_s_ = S(0);
    disturbed_ = false;
  }
  // norm: |m|; sin_dip: m_earth.z / |m|; dt: time since the previous reading; moving:
  // the sensor is turning. Returns the factor (0 = reject, else 0 < f <= 1) by which the
  // filter scales its magnetometer gain.
  // The undisturbed reading (nearly every one) is handled inline; the rest (first
  // reading, a disturbance, the new-field test) out of line.
  IMU_FUSION_HOT_BLOCK S update(const MagRejectParams<S>& p, S norm_raw, S sin_dip_raw, S dt, bool moving) {
    age_s_ += dt;
    if (!have_ref_) return firstReading(norm_raw, sin_dip_raw);
    if (!c_.matches(p, dt)) c_.design(p, dt);
    norm_lp_ += (norm_raw - norm_lp_) * c_.k_current;
    sin_dip_lp_ += (sin_dip_raw - sin_dip_lp_) * c_.k_current;
    const S norm = norm_lp_, sin_dip = sin_dip_lp_;
    if (!(p.mag_norm_threshold > S(0))) { disturbed_ = false; return S(1); }
    disturbed_ = departs(p, norm, sin_dip, ref_norm_, ref_sin_dip_, ref_cos2_dip_);
    if (disturbed_) return disturbedReading(p, norm, sin_dip, dt, moving);
    const S k = c_.k_ref;
    ref_norm_ += (norm - ref_norm_) * k;
    setRef(ref_norm_, ref_sin_dip_ + (sin_dip - ref_sin_dip_) * k);
    rejection_time_s_ = rejection_time_s_ - dt * p.mag_rejection_factor;
    if (rejection_time_s_ < S(0)) rejection_time_s_ = S(0);
    have_candidate_ = false;
    return S(1);
  }
  bool disturbed() const { return disturbed_; }
  S referenceNorm() const { return ref_norm_; }

 private:
  // The three low-pass gains for the reading interval, recomputed only when the
  // interval moves by more than 1 % or a time constant changes (one test per reading).
  struct Coefficients {
    S dt = S(-1), tau_current = S(-1), tau_ref = S(-1);
    S k_current = S(0), k_ref = S(0), k_cand = S(0);
    bool matches(const MagRejectParams<S>& p, S dt_s) const {
      return sameStep(dt_s, dt) && tau_current == p.mag_current_tau_s && tau_ref == p.mag_ref_tau_s;
    }
    void design(const MagRejectParams<S>& p, S dt_s) {
      dt = dt_s;
      tau_current = p.mag_current_tau_s;
      tau_ref = p.mag_ref_tau_s;
      k_current = lowPassGain(p.mag_current_tau_s, dt_s);
      k_ref = lowPassGain(p.mag_ref_tau_s, dt_s);
      k_cand = lowPassGain(S(1), dt_s);  // the candidate field's averaging, 1 s
    }
  };
  S firstReading(S norm_raw, S sin_dip_raw) {
    norm_lp_ = norm_raw;
    sin_dip_lp_ = sin_dip_raw;
    setRef(norm_lp_, sin_dip_lp_);
    return S(1);
  }
  // Disturbed: is it a consistent new field?
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  S disturbedReading(const MagRejectParams<S>& p, S norm, S sin_dip, S dt, bool moving) {
    if (!have_candidate_ ||
        departs(p, norm, sin_dip, cand_norm_, cand_sin_dip_, S(1))) {
      cand_norm_ = norm;
      cand_sin_dip_ = sin_dip;
      candidate_time_s_ = S(0);
      have_candidate_ = true;
    } else {
      const S k = c_.k_cand;
      cand_norm_ += (norm - cand_norm_) * k;
      cand_sin_dip_ += (sin_dip - cand_sin_dip_) * k;
      if (moving) candidate_time_s_ += dt;
      const S needed = age_s_ < p.mag_startup_time_s ? p.mag_new_field_first_time_s : p.mag_new_field_time_s;
      if (candidate_time_s_ >= needed) {
        setRef(cand_norm_, cand_sin_dip_);
        have_candidate_ = false;
        rejection_time_s_ = S(0);
        disturbed_ = false;
        return S(1);
      }
    }
    rejection_time_s_ += dt;
    if (rejection_time_s_ < p.mag_max_rejection_time_s) return S(0);
    return p.mag_rejection_factor > S(1) ? S(1) / p.mag_rejection_factor : S(1);
  }
  void setRef(S norm, S sin_dip) {
    ref_norm_ = norm;
    ref_sin_dip_ = clampValue(sin_dip, S(-1), S(1));
    ref_cos2_dip_ = S(1) - ref_sin_dip_ * ref_sin_dip_;
    have_ref_ = true;
  }
  // Dip compared through sin(dip): d(sin) = cos(dip) d(dip), so the angle threshold maps
  // to cos(dip) * threshold (no asin in the hot path); both sides squared (no sqrt for
  // cos(dip)): |d sin| > thr * max(cos, 0.2)  <=>  d sin^2 > thr^2 * max(cos^2, 0.04).
  static bool departs(const MagRejectParams<S>& p, S norm, S sin_dip, S rn, S rs, S rc2) {
    const S thr = p.mag_dip_threshold_rad;
    const S d = sin_dip - rs;
    const bool dip_departs = thr < S(0) || d * d > thr * thr * (rc2 > S(0.04) ? rc2 : S(0.04));
    return sm::fabs(norm - rn) > p.mag_norm_threshold * rn || dip_departs;
  }

  bool have_ref_ = false, have_candidate_ = false, disturbed_ = false;
  S ref_norm_ = S(0), ref_sin_dip_ = S(0), ref_cos2_dip_ = S(1);
  S cand_norm_ = S(0), cand_sin_dip_ = S(0);
  S norm_lp_ = S(0), sin_dip_lp_ = S(0);
  Coefficients c_;
  S rejection_time_s_ = S(0), candidate_time_s_ = S(0), age_s_ = S(0);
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

}  // namespace orientation
}  // namespace imu_fusion
