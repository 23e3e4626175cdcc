// Accelerometer preprocessor of the portable orientation core (Mahony and the default
// filter): removes from the specific force what is not gravity but can be predicted:
//   - the rigid-body acceleration of the accelerometer's offset r from the gyroscope,
//     omegadot x r + omega x (omega x r) (lever arm),
//   - the centripetal acceleration of a coordinated turn, omega x v with v along body x,
//     when a forward speed is known (measured, or the configured airspeed),
//   - the forward acceleration dv/dt along body x, from successive measured speeds
//     matched with the accelerometer over the same interval;
// without a speed it lowers the accelerometer's trust while the vehicle keeps turning
// about the vertical.
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/gravity.h"
#include "imu_fusion/orientation/low_pass.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

// Gravity's magnitude the orientation filters assume by default, m/s^2 (the
// accelerometer input is in m/s^2): standard gravity, the stack's one constant.
template <typename S>
constexpr S defaultGravityMps2() { return S(kStandardGravityMps2); }

// The accelerometer model of Mahony and the default filter. Defaults describe the board
// of the thesis (table 2) and an RC aircraft; all are runtime-settable.
template <typename S>
struct AccelParams {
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
  // Also remove the forward (linear) acceleration dv/dt along body x, from successive
  // measured speeds matched with the accelerometer over the same interval. Only while a
  // measured speed is known (never from airspeed_mps, which is constant).
  bool forward_accel_compensation = true;
  // Without a known speed: the accelerometer's trust falls as threshold/|turn rate| once
  // the low-passed turn rate about the vertical exceeds this, rad/s (<= 0 disables).
  S turn_rate_threshold_rad_s = S(0);
  // Time constant of the turn-rate low-pass, s (a turn is sustained, a wiggle is not).
  S turn_rate_tau_s = S(2);
  // Magnitude of gravity, m/s^2.
  S gravity_mps2 = defaultGravityMps2<S>();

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
    v("gravity_mps2", gravity_mps2, "gravity magnitude, m/s^2");
  }
};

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
  void setLever(const AccelParams<S>& p) {
    r = Vec3<S>(p.lever_arm_x_m, p.lever_arm_y_m, p.lever_arm_z_m);
    lever_active = r.squaredNorm() > S(0);
  }
  void design(const AccelParams<S>& p, S dt_s) {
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
  // Designs the filter's coefficients for p and dt, and restarts the angular
  // acceleration's estimate when the lever arm changed (it is kept as omegadot x r).
  void design(AccelPreprocessorCoefficients<S>* c, const AccelParams<S>& p, S dt) {
    c->design(p, dt);
    useLever(*c);
  }
  // Returns the corrected specific force, with coefficients designed (design()) for about
  // this dt. `up_body` is the current estimate of the earth's up axis in the sensor frame
  // (for the turn rate). `trust` gets a factor in (0, 1] by which the filter should scale
  // its accelerometer gain. The lever-arm terms come from g x r: omega x (omega x r) =
  // omega x (g x r), and the low-pass of (omega - omega_prev) x r / dt is the low-passed
  // omegadot times r (both linear).
  Vec3<S> apply(const AccelParams<S>& p, const AccelPreprocessorCoefficients<S>& c, const Vec3<S>& gyr,
                const Vec3<S>& acc, const Vec3<S>& up_body, S dt, S* trust) {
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
  void speedTerms(const AccelParams<S>& p, const AccelPreprocessorCoefficients<S>& c, const Vec3<S>& gyr,
                  const Vec3<S>& up_body, S step, Vec3<S>* a_io, S* trust) {
    Vec3<S>& a = *a_io;
    S speed = S(0);
    bool forward = false;
    if (speed_age_s_ <= p.speed_timeout_s) {
      speed = speed_mps_;
      forward = fwd_valid_ && p.forward_accel_compensation;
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
  void updateForwardAccel(const AccelParams<S>& p) {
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
};

}  // namespace orientation
}  // namespace imu_fusion
