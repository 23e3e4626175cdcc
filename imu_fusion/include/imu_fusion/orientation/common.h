// Building blocks shared by every orientation filter of the portable core:
//   - AccelPreprocessor: removes the rigid-body acceleration of the accelerometer's
//     offset from the gyroscope (lever arm, omega x (omega x r) + omegadot x r) and the
//     centripetal acceleration of a coordinated turn (omega x v, v along body x) and the
//     forward acceleration dv/dt (from successive measured speeds) when a forward speed is
//     known; without one it lowers the accelerometer's trust while the vehicle keeps
//     turning about the vertical.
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
// working on a coefficient cache of their own. The plausibility limits are squared once
// (InputLimits: one comparison per reading); the lever-arm terms share g x r (omegadot x r
// is low-passed as it stands); the speed terms are skipped while no speed, reference speed,
// airspeed or turn heuristic exists; the magnetometer monitor's filters call
// updateKnownParams() (no comparison of the parameters per reading, paramsChanged() on
// setParams()) with its thresholds squared per parameter set.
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
  // 1: also remove the forward (linear) acceleration dv/dt along body x, from successive
  // measured speeds matched with the accelerometer over the same interval
  // (AccelPreprocessor::setForwardSpeed); 0: off. Only while a measured speed is known
  // (never from airspeed_mps, which is constant).
  S forward_accel_compensation = S(1);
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
    v("forward_accel_compensation", forward_accel_compensation,
      "1: remove the forward acceleration dv/dt of the measured speed (GPS-interval matched), 0: off");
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

// The plausibility limits squared once per parameter set (the filters' coefficients),
// each clamped to the largest finite value: then n2 <= limit2 also rejects an infinite
// n2, so the per-sample test is one comparison (NaN fails it, and a NaN limit rejects
// everything, as the unsquared tests did).
template <typename S>
struct InputLimits {
  S gyr2 = S(0), acc2 = S(0);
  static S finiteSquare(S v) {
    const S v2 = v * v;
    return v2 > sm::largest<S>() ? sm::largest<S>() : v2;
  }
  void design(const CommonParams<S>& p) {
    gyr2 = finiteSquare(p.max_gyro_rad_s);
    acc2 = finiteSquare(p.max_acc_mps2);
  }
  bool gyroOk(S g2) const { return g2 <= gyr2; }
  bool accOk(S a2) const { return a2 > S(1e-6) && a2 <= acc2; }
};

// The gate each filter's update opens with: the time step positive and finite, clamped to
// max_dt_s, and the gyro reading valid (|g|^2 against the squared limit: NaN and Inf
// fail). Returns false when the update must be skipped; otherwise *dt is clamped, *g2 is
// |g|^2 (the filters reuse it) and *new_step says whether dt is more than 1 % (sample
// jitter) from designed_dt_s, the step the filter's coefficients were designed for (then
// they must be designed again).
// One helper rather than a copy per filter, so that the filters reject exactly the same
// inputs (the NaN/Inf/dt <= 0/huge dt cases of test_orientation_filters) and this order of
// tests, tuned for the per-sample path, lives in one place: dt's finiteness is tested only
// above max_dt_s or on a new step (an infinite dt fails sameStep against any designed,
// finite step), so a common step costs two comparisons and sameStep. Inline: it is the
// first thing on the hot path, and its branches fold into the caller's.
template <typename S>
IMU_FUSION_HOT_INLINE bool acceptStepAndGyro(S* dt, S max_dt_s, S designed_dt_s, const InputLimits<S>& lim,
                                             const Vec3<S>& g, S* g2, bool* new_step) {
  S d = *dt;
  if (!(d > S(0))) return false;
  if (d > max_dt_s) {
    if (!sm::isFinite(d)) return false;
    d = max_dt_s;
  }
  const bool fresh = !sameStep(d, designed_dt_s);
  if (fresh && !sm::isFinite(d)) return false;
  const S n2 = g.squaredNorm();
  if (!lim.gyroOk(n2)) return false;
  *dt = d;
  *g2 = n2;
  *new_step = fresh;
  return true;
}

// Per-step constants of AccelPreprocessor.
template <typename S>
struct AccelPreprocessorCoefficients {
  S dt = S(-1), inv_dt = S(0), k_omega_dot = S(0), k_turn = S(0);
  // The angular acceleration's low-pass y' = (1 - k) y + (k / dt) (omega - omega_prev):
  // 1 - k and k / dt for the designed step.
  S keep_omega_dot = S(1), k_omega_dot_inv_dt = S(0);
  S omega_dot_tau = S(-1), turn_tau = S(-1);
  // The lever arm and whether it is non-zero (no test of |r| per sample).
  Vec3<S> r;
  bool lever_active = false;
  // A configured airspeed or the turn heuristic: the speed terms run even without a
  // measured speed.
  bool speed_params = false;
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
    keep_omega_dot = S(1) - k_omega_dot;
    k_omega_dot_inv_dt = k_omega_dot * inv_dt;
    k_turn = lowPassGain(p.turn_rate_tau_s, dt_s);
    speed_params = p.airspeed_mps > S(0) || p.turn_rate_threshold_rad_s > S(0);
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
  // Largest plausible forward acceleration, in g: a speed difference implying more is
  // taken for a GPS glitch (a jump) and dropped rather than removed from the
  // accelerometer. 2 g covers a hand launch or a take-off run with margin (a bungee or
  // catapult peak is briefer than a GPS interval, so its 1 s mean stays below it).
  static constexpr double kMaxForwardAccelG = 2.0;
  // Shortest time base of the speed difference, s: with a 5-10 Hz GPS the reference
  // speed is kept until it is this old, so the difference spans about 0.5 s (10 Hz speed
  // noise of ~0.05 m/s differentiated over 0.1 s would be ~0.7 m/s^2 of noise, over
  // 0.5 s ~0.14 m/s^2) without adding delay at 1-2 Hz. 0.45 rather than 0.5 lies between
  // whole numbers of 10, 5, 4 and 2 Hz intervals, so jitter does not change the base.
  static constexpr double kMinSpeedBaseS = 0.45;
  // A difference over more than this many typical intervals (a GPS outage) is dropped.
  static constexpr double kMaxGapFactor = 2.5;

  void reset() {
    have_prev_ = false;
    omega_dot_r_ = Vec3<S>();
    turn_rate_lp_ = S(0);
    speed_age_s_ = S(1e9);
    have_ref_speed_ = false;
    speed_pending_ = false;
    ref_age_s_ = S(1e9);
    typical_interval_s_ = S(0);
    fwd_accel_mps2_ = S(0);
    fwd_valid_ = false;
    r_sum_ = S(0);
    fwd_offset_ = S(0);
  }
  // Measured forward speed along body x (m/s); NaN/Inf ignored. Successive speeds also
  // give the forward acceleration (forward_accel_compensation), timed by the dt of the
  // samples applied in between.
  //
  // Delay, and why the accelerometer is matched to the GPS interval: the difference of
  // two speeds 1 s apart (1 Hz GPS) is the mean acceleration over that second, centred
  // 0.5 s ago; subtracting it, held until the next speed, from each accelerometer sample
  // would lag the true acceleration by 0.5-1.5 s, so every change of acceleration would
  // leave a second of uncompensated (or doubly compensated) acceleration: on the virtual
  // board's take-off run that still left 5.9 deg of pitch error (16.4 without, both with
  // tau_acc_damping 0.5). Instead,
  // as ArduPilot's DCM compares the GPS velocity change with the accelerometer integrated
  // over the same interval, the preprocessor integrates the forward specific force the
  // current estimate does not explain, r = a_x - g up_x, over each GPS interval: its mean
  // is the interval's forward acceleration plus g times the estimate's mean pitch error,
  // and the GPS difference is the acceleration alone. Their difference, the mean pitch
  // error, is what the accelerometer's x axis then reports to the filter (a_x = g up_x +
  // mean(r) - dv/dt) until the next speed: free of the acceleration however it changes,
  // at the price of a pitch observation 0.5-1.5 s old and only once per GPS interval. The
  // filters correct tilt over seconds (tau_acc_s 3 s, Mahony 1/kp 10 s), much slower than
  // that delay, so they stay stable and converge (test_orientation_forward_accel). Take-off
  // run on the virtual board: worst tilt error 0.7 deg (13.8 without).
  void setForwardSpeed(S speed_mps) {
    if (!sm::isFinite(speed_mps)) return;
    speed_mps_ = speed_mps;
    speed_age_s_ = S(0);
    speed_pending_ = true;  // differenced in apply(), which has the parameters
  }
  // The latest forward acceleration from the speeds (the mean over the last GPS
  // interval; 0 when there is none), m/s^2.
  S forwardAccel() const { return fwd_accel_mps2_; }
  // Returns the corrected specific force. `up_body` is the current estimate of the
  // earth's up axis in the sensor frame (for the turn rate). `trust` gets a factor in
  // (0, 1] by which the filter should scale its accelerometer gain.
  Vec3<S> apply(const CommonParams<S>& p, const Vec3<S>& gyr, const Vec3<S>& acc,
                const Vec3<S>& up_body, S dt, S* trust) {
    if (dt > S(0) && !own_.matches(p, dt)) design(&own_, p, dt);
    else { own_.setLever(p); useLever(own_); }  // (cheap) a dt <= 0 still removes the lever-arm terms
    own_.speed_params = p.airspeed_mps > S(0) || p.turn_rate_threshold_rad_s > S(0);
    return apply(p, own_, gyr, acc, up_body, dt, trust);
  }
  // Designs the filter's coefficients for p and dt, and restarts the angular
  // acceleration's estimate when the lever arm changed (it is kept as omegadot x r).
  void design(AccelPreprocessorCoefficients<S>* c, const CommonParams<S>& p, S dt) {
    c->design(p, dt);
    useLever(*c);
  }
  // The same with coefficients the filter designed (design()) for (about) this dt.
  //
  // Speed: the lever-arm terms are formed from g x r once (omega x (omega x r) =
  // omega x (g x r), and omegadot x r is low-passed as it stands: the low-pass and the
  // cross product with the constant r are linear, so the low-pass of
  // (omega - omega_prev) x r / dt is (low-passed omegadot) x r, from the previous g x r);
  // without a known speed, a reference speed or the turn heuristic the speed terms are
  // skipped (nothing to subtract, nothing to integrate), and when nothing at all is
  // subtracted the input is returned as it is.
  IMU_FUSION_HOT_BLOCK Vec3<S> apply(const CommonParams<S>& p, const AccelPreprocessorCoefficients<S>& c,
                                      const Vec3<S>& gyr, const Vec3<S>& acc, const Vec3<S>& up_body, S dt,
                                      S* trust) {
    Vec3<S> a = acc;
    // Lever arm: a_meas = a_ref + omegadot x r + omega x (omega x r).
    // The filters design c whenever their parameters change, so c.r is p's lever arm.
    if (c.lever_active) {
      const Vec3<S> gr = gyr.cross(c.r);
      // The first sample (no previous one): with prev_gr_ = gr the step below leaves
      // omega_dot_r_ at the 0 it was reset to (0 * keep + 0 * kid), as skipping it would.
      if (!have_prev_) prev_gr_ = gr;
      if (dt > S(0)) {
        // The exact step for the derivative (the cached k/dt only when dt is that step).
        const S kid = dt == c.dt ? c.k_omega_dot_inv_dt : c.k_omega_dot / dt;
        omega_dot_r_ = omega_dot_r_ * c.keep_omega_dot + (gr - prev_gr_) * kid;
      }
      prev_gr_ = gr;
      a -= omega_dot_r_ + gyr.cross(gr);
      // One test for both: a non-finite omegadot (reset to 0) or result (the input
      // returned) shows in a.
      if (!a.isFinite()) a = leverFallback(acc, gyr);
    }
    have_prev_ = true;

    // Coordinated turn: body velocity v = (speed, 0, 0), so the inertial acceleration is
    // omega x v plus d(speed)/dt along x, both of which the accelerometer sees.
    // (A dt <= 0 or NaN does not age the speed.)
    if (speed_pending_) updateForwardAccel(p);
    const S step = dt > S(0) ? dt : S(0);
    speed_age_s_ += step;
    ref_age_s_ += step;
    *trust = S(1);
    if (c.speed_params || have_ref_speed_ || speed_age_s_ <= p.speed_timeout_s) {
      speedTerms(p, c, gyr, up_body, step, &a, trust);
      if (!a.isFinite()) a = acc;
    }
    return a;
  }
  // The low-passed turn rate about the vertical (only tracked while
  // turn_rate_threshold_rad_s > 0: it is used for nothing else), rad/s.
  S turnRate() const { return turn_rate_lp_; }

 private:
  // The speed-dependent part of apply(): the coordinated-turn and forward-acceleration
  // removal, or the trust of the turn heuristic.
  void speedTerms(const CommonParams<S>& p, const AccelPreprocessorCoefficients<S>& c, const Vec3<S>& gyr,
                  const Vec3<S>& up_body, S step, Vec3<S>* a_io, S* trust) {
    Vec3<S>& a = *a_io;
    S speed = S(0);
    bool forward = false;
    if (speed_age_s_ <= p.speed_timeout_s) {
      speed = speed_mps_;
      forward = fwd_valid_ && p.forward_accel_compensation > S(0.5);
    } else if (p.airspeed_mps > S(0)) {
      speed = p.airspeed_mps;
    }
    if (p.turn_rate_threshold_rad_s > S(0)) {
      const S turn_rate = gyr.dot(up_body);
      turn_rate_lp_ += (turn_rate - turn_rate_lp_) * c.k_turn;
    }
    if (speed > S(0)) {
      a -= gyr.cross(Vec3<S>(speed, 0, 0));
    } else if (p.turn_rate_threshold_rad_s > S(0)) {
      const S t = sm::fabs(turn_rate_lp_);
      if (t > p.turn_rate_threshold_rad_s) *trust = p.turn_rate_threshold_rad_s / t;
    }
    // Forward acceleration, matched to the GPS interval (setForwardSpeed): integrate the
    // forward specific force the estimate does not explain (only needed once there is a
    // reference speed: updateForwardAccel restarts the integral at each speed); while an
    // interval's result is known, the x axis reports the estimate's gravity plus that
    // interval's mean pitch error instead of the raw (accelerating) reading.
    if (have_ref_speed_) {  // (forward implies it)
      const S g_x = p.gravity_mps2 * up_body.x;
      r_sum_ += (a.x - g_x) * step;
      if (forward) a.x = g_x - fwd_offset_;
    }
  }
  // A non-finite lever-arm result: omegadot restarts from 0 if it is the culprit, and the
  // input is returned if the result is still not finite.
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  Vec3<S> leverFallback(const Vec3<S>& acc, const Vec3<S>& gyr) {
    // (Formed again from the inputs so that the hot path keeps its vectors in registers.)
    const Vec3<S> centripetal = gyr.cross(prev_gr_);
    Vec3<S> a = acc;
    if (!omega_dot_r_.isFinite()) {
      omega_dot_r_ = Vec3<S>();
      a -= centripetal;
    } else {
      a -= omega_dot_r_ + centripetal;
    }
    return a.isFinite() ? a : acc;
  }
  // The lever-arm state is valid for one r: a new one restarts the angular acceleration.
  void useLever(const AccelPreprocessorCoefficients<S>& c) {
    if (c.r.x == lever_r_.x && c.r.y == lever_r_.y && c.r.z == lever_r_.z) return;
    lever_r_ = c.r;
    omega_dot_r_ = Vec3<S>();
    have_prev_ = false;
  }

  bool have_prev_ = false;
  Vec3<S> prev_gr_;      // g x r of the previous sample
  Vec3<S> omega_dot_r_;  // low-passed omegadot x r, m/s^2
  Vec3<S> lever_r_;      // the r of prev_gr_ and omega_dot_r_
  S turn_rate_lp_ = S(0);
  // dv/dt from the latest measured speed and the reference speed (the speed of the last
  // difference, ref_age_s_ ago), and the offset fwd_offset_ = dv/dt - mean(r) over the
  // same interval. A first or lone speed (no reference, or one older than
  // speed_timeout_s), a gap much longer than the typical interval, or an implausible
  // value gives no estimate (the raw x axis is used) and restarts from this speed; a
  // speed sooner than kMinSpeedBaseS after the reference keeps the reference, the running
  // integral and the held estimate.
  void updateForwardAccel(const CommonParams<S>& p) {
    speed_pending_ = false;
    const S speed_mps = speed_mps_;
    const S interval = ref_age_s_;
    if (have_ref_speed_ && interval < S(kMinSpeedBaseS)) return;
    S acc = S(0);
    fwd_valid_ = false;
    if (have_ref_speed_ && interval <= p.speed_timeout_s) {
      const S gap_limit = S(kMaxGapFactor) * typical_interval_s_;
      if (typical_interval_s_ <= S(0) || interval <= gap_limit) {
        acc = (speed_mps - ref_speed_mps_) / interval;
        const S offset = acc - r_sum_ / interval;
        // |dv/dt| beyond the bound (or not finite: finite speeds of opposite huge values
        // overflow in float) is a glitch; NaN fails the comparisons and is dropped too.
        if (sm::fabs(acc) <= S(kMaxForwardAccelG) * p.gravity_mps2 && sm::isFinite(offset)) {
          fwd_valid_ = true;
          fwd_offset_ = offset;
        } else {
          acc = S(0);
        }
      }
      // The typical interval follows the GPS rate (also after a rate change), slowly.
      typical_interval_s_ = typical_interval_s_ <= S(0) ? interval
                                                        : typical_interval_s_ + S(0.2) * (interval - typical_interval_s_);
    }
    fwd_accel_mps2_ = acc;
    r_sum_ = S(0);
    ref_speed_mps_ = speed_mps;
    ref_age_s_ = S(0);
    have_ref_speed_ = true;
  }

  S speed_mps_ = S(0);
  S speed_age_s_ = S(1e9);
  // Forward acceleration from the speed differences (updateForwardAccel).
  bool have_ref_speed_ = false;
  S ref_speed_mps_ = S(0);
  S ref_age_s_ = S(1e9);
  S typical_interval_s_ = S(0);
  S fwd_accel_mps2_ = S(0);
  bool fwd_valid_ = false;      // fwd_offset_ holds an interval's result
  S fwd_offset_ = S(0);         // dv/dt - mean(r) of the last interval, m/s^2
  S r_sum_ = S(0);              // integral of r = a_x - g up_x since the reference, m/s
  bool speed_pending_ = false;  // a speed arrived since the last apply()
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
  S update(const MagRejectParams<S>& p, S norm_raw, S sin_dip_raw, S dt, bool moving) {
    if (!c_.paramsMatch(p)) paramsChanged();
    return updateKnownParams(p, norm_raw, sin_dip_raw, dt, moving);
  }
  // update() for a filter that calls paramsChanged() whenever p changes: no comparison of
  // p with the designed coefficients per reading, only of the reading interval.
  IMU_FUSION_HOT_BLOCK S updateKnownParams(const MagRejectParams<S>& p, S norm_raw, S sin_dip_raw, S dt,
                                           bool moving) {
    age_s_ += dt;
    if (!have_ref_) return firstReading(norm_raw, sin_dip_raw);
    if (!sameStep(dt, c_.dt)) c_.design(p, dt);
    norm_lp_ += (norm_raw - norm_lp_) * c_.k_current;
    sin_dip_lp_ += (sin_dip_raw - sin_dip_lp_) * c_.k_current;
    const S norm = norm_lp_, sin_dip = sin_dip_lp_;
    if (!c_.enabled) { disturbed_ = false; return S(1); }
    // departs() with the thresholds of the coefficients (squared once).
    const S d = sin_dip - ref_sin_dip_;
    const S rc2 = ref_cos2_dip_ > S(0.04) ? ref_cos2_dip_ : S(0.04);
    disturbed_ = sm::fabs(norm - ref_norm_) > c_.norm_thr * ref_norm_ || d * d > c_.dip_thr2 * rc2 ||
                 c_.dip_always;
    if (disturbed_) return disturbedReading(p, norm, sin_dip, dt, moving);
    const S k = c_.k_ref;
    ref_norm_ += (norm - ref_norm_) * k;
    setRef(ref_norm_, ref_sin_dip_ + (sin_dip - ref_sin_dip_) * k);
    // The rejection time decays (to 0, where it nearly always is: nothing to do then
    // while the decay factor is a finite non-negative number and dt >= 0).
    if (rejection_time_s_ != S(0) || !c_.decay_ok || !(dt >= S(0))) {
      rejection_time_s_ = rejection_time_s_ - dt * p.mag_rejection_factor;
      if (rejection_time_s_ < S(0)) rejection_time_s_ = S(0);
    }
    have_candidate_ = false;
    return S(1);
  }
  // Forget the designed coefficients (the parameters changed).
  void paramsChanged() { c_.dt = S(-1); }
  bool disturbed() const { return disturbed_; }
  S referenceNorm() const { return ref_norm_; }

 private:
  // The three low-pass gains for the reading interval, recomputed only when the
  // interval moves by more than 1 % or a parameter changes; the thresholds as the
  // comparisons use them.
  struct Coefficients {
    S dt = S(-1), tau_current = S(-1), tau_ref = S(-1), norm_thr_p = S(0), dip_thr_p = S(0), factor_p = S(0);
    S k_current = S(0), k_ref = S(0), k_cand = S(0);
    S norm_thr = S(0), dip_thr2 = S(0);
    bool enabled = false, dip_always = false, decay_ok = false;
    // Compared as bit patterns would be, but NaN parameters (which compare unequal to
    // themselves) simply redesign every reading.
    bool paramsMatch(const MagRejectParams<S>& p) const {
      return tau_current == p.mag_current_tau_s && tau_ref == p.mag_ref_tau_s &&
             norm_thr_p == p.mag_norm_threshold && dip_thr_p == p.mag_dip_threshold_rad &&
             factor_p == p.mag_rejection_factor;
    }
    void design(const MagRejectParams<S>& p, S dt_s) {
      dt = dt_s;
      tau_current = p.mag_current_tau_s;
      tau_ref = p.mag_ref_tau_s;
      norm_thr_p = p.mag_norm_threshold;
      dip_thr_p = p.mag_dip_threshold_rad;
      factor_p = p.mag_rejection_factor;
      k_current = lowPassGain(p.mag_current_tau_s, dt_s);
      k_ref = lowPassGain(p.mag_ref_tau_s, dt_s);
      k_cand = lowPassGain(S(1), dt_s);  // the candidate field's averaging, 1 s
      enabled = p.mag_norm_threshold > S(0);
      norm_thr = p.mag_norm_threshold;
      const S thr = p.mag_dip_threshold_rad;
      dip_thr2 = thr * thr;
      dip_always = thr < S(0);
      decay_ok = p.mag_rejection_factor >= S(0) && p.mag_rejection_factor <= sm::largest<S>();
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
