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
// Coordinated turns and the lever arm are handled by the shared AccelPreprocessor; the
// accelerometer's trust factor slows the low-pass (trusting it less).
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
// Speed (the same maths, fewer operations): every gain is designed once per time step
// change (Coefficients); the heading correction is kept as the quaternion about z it
// stands for (no sin/cos per output) and its error is found from the measured and the
// current heading directions (atan2 only for errors above 7 deg); the tilt correction's
// shortest-arc quaternion is formed unnormalised and normalised once; products of unit
// quaternions are renormalised by a series instead of sqrt and division; q_tilt * q_gyr
// is formed once per update and kept (the magnetometer step and quaternion() reuse it).
// The update's longest dependency chain (reading -> a in I -> low-pass -> v -> two square
// roots and a division -> q_tilt, q_tg -> magnetometer step) is shortened: |v| is taken
// from the low-pass output (|v| = |y|, so its square root runs alongside the rotation) and
// the products with the tilt correction are formed unnormalised, alongside the square root
// and division, then scaled; the heading's series are evaluated in Estrin's form. The
// parameter-only constants (squared input limits, the monitor's motion threshold, the
// bias bound squared) are designed in setParams() (ParamCoefficients).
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
    v("tau_acc_damping", tau_acc_damping, "damping ratio of the accelerometer low-pass (0.707 Butterworth)");
    v("tilt_hold_rate_rad_s", tilt_hold_rate_rad_s,
      "tilt hold: perpendicular gyro rate below which the sensor counts as not tilting, rad/s (0 off)");
    v("tilt_hold_cross_axis", tilt_hold_cross_axis,
      "tilt hold: gyro cross-axis error, fraction of the rate about the vertical");
    common.visit(v);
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
    // q_tilt * q_gyr (sensor -> E') as of the end of the last update: the magnetometer
    // step and quaternion() use it instead of forming the product again.
    Quat<S> q_tg;
    // Heading correction E' -> ENU: the rotation by delta about z, kept as the unit
    // quaternion (cos(delta/2), 0, 0, sin(delta/2)) with w >= 0 (delta in [-pi, pi]).
    S heading_w = S(1), heading_z = S(0);
    // Half of the last gyro step, exp(theta/2) (sensor frame): q_tg * conj(half_step) is
    // the orientation at the middle of that step, the instant of its readings.
    Quat<S> half_step;
    LowPass2Vec3<S> acc_lp_i;  // low-passed specific force in I, m/s^2
    S acc_lp2 = S(0);          // |acc_lp_i.y|^2 (formed by the tilt correction)
    Vec3<S> bias;           // gyro bias estimate, rad/s
    // |gyro|^2 of the last update (the magnetometer monitor's motion test needs no more).
    S last_gyr2 = S(0);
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
  // Coefficients derived from Params and the time step, recomputed only when dt changes.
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
  // Constants that depend on the parameters only, designed when they are set.
  struct ParamCoefficients {
    InputLimits<S> lim;
    S moving_rate2 = S(0);     // mag_new_field_min_rate_rad_s^2
    S bias_limit2 = S(-1);     // bias_limit_rad_s^2, -1 for a negative limit
    void design(const Params& p) {
      lim.design(p.common);
      moving_rate2 = p.mag.mag_new_field_min_rate_rad_s * p.mag.mag_new_field_min_rate_rad_s;
      const S l = p.bias_limit_rad_s;
      bias_limit2 = l >= S(0) ? l * l : S(-1);
    }
  };

  explicit Decoupled(const Params& p = Params()) : p_(p) { pc_.design(p_); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    pc_.design(p_);
    c_.dt = S(-1);
    cm_.dt = S(-1);
    mag_mon_.paramsChanged();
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
    // dt positive, finite and clamped, the gyro valid (common.h); validAcc against the
    // squared limit.
    const Vec3<S> g = Vec3<S>::fromArray(gyr);
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.common.max_dt_s, c_.dt, pc_.lim, g, &g2, &new_step)) return;
    const Vec3<S> acc_raw = Vec3<S>::fromArray(acc);
    const bool acc_ok = pc_.lim.accOk(acc_raw.squaredNorm());
    if (!s_.initialised) {
      if (acc_ok) initialise(g, acc, dt);
      return;
    }
    if (new_step) updateCoefficients(dt);
    s_.last_gyr2 = g2;
    s_.time_since_mag_s += dt;

    // Strapdown integration of the bias-corrected gyro into I.
    Vec3<S> gc = g - s_.bias;
    // Tilt hold: the rate about the vertical (estimated at the last accelerometer step)
    // and the rest; not tilting, the rest is shrunk by its error bound (to zero within it).
    S g_par = S(0);
    Vec3<S> g_perp;
    if (c_.hold_rate2 > S(0)) {
      g_par = gc.dot(s_.up_body);
      g_perp = gc - s_.up_body * g_par;
      if (s_.tilt_hold) {
        const S n2 = g_perp.squaredNorm(), b2 = c_.hold_rate2 + c_.hold_cross2 * g_par * g_par;
        // Within the bound gc - g_perp is gc's part along the vertical (one product
        // from g_par instead of a difference after g_perp: shorter dependency chain).
        if (n2 <= b2) gc = s_.up_body * g_par;
        else gc -= g_perp * sm::sqrt(b2 / n2);
      }
    }
    // The half step h = exp(theta/2); mid = q_gyr * h: the orientation at the middle of
    // the step, the instant of the accelerometer and magnetometer readings (header). The
    // whole step is h*h = (2 h.w^2 - 1, 2 h.w h.xyz) = 2 h.w h - 1 (the same axis: no
    // series of its own), so the step's product p = q_gyr * h*h = 2 h.w mid - q_gyr
    // comes from mid by 4 products and 4 differences instead of a second quaternion
    // product (the same value but for rounding). p: before renormalisation, unit to
    // rounding (the series of fromRotationVectorFast is unit to < 1e-9 even at its 0.5 rad
    // limit). The accelerometer is rotated by mid, formed from the old q_gyr, so that
    // neither p nor its renormalisation is on the loop-carried chain q_gyr -> a_i ->
    // acc_lp -> tilt correction -> bias -> q_gyr (q_gyr's own chain grows by one product
    // and one difference).
    const Quat<S> h = Quat<S>::fromRotationVectorFast(gc * (S(0.5) * dt));
    s_.half_step = h;
    const Quat<S>& q0 = s_.q_gyr;
    const Quat<S> mid = q0 * h;
    const S hw2 = S(2) * h.w;
    const Quat<S> p(hw2 * mid.w - q0.w, hw2 * mid.x - q0.x, hw2 * mid.y - q0.y, hw2 * mid.z - q0.z);
    // renormalized() always returns a finite quaternion (normalized() gives the identity
    // for a non-finite one), so neither q_gyr nor q_tilt below needs a finiteness test.
    s_.q_gyr = p.renormalized();

    if (!acc_ok) {
      gyroOnly(dt);
      return;
    }
    {
      const Quat<S> q_tg = s_.q_tilt * s_.q_gyr;
      const Vec3<S> up_body = q_tg.rotateInverseUnitZ();
      S trust = S(1);
      const Vec3<S> a = pre_.apply(p_.common, c_.pre, g, acc_raw, up_body, dt, &trust);
      const bool resting = rest_.update(c_.rest, g, a, dt);
      if (c_.hold_rate2 > S(0)) {
        s_.tilt_hold = tilt_rest_.update(c_.rest, c_.hold_rate2, c_.hold_cross2, g_par, g_perp,
                                         s_.acc_lp2, dt);
        s_.up_body = up_body;
      } else {
        s_.tilt_hold = false;
      }
      // No gating by |a|: dropping the samples where |a| is far from g would bias the
      // average (accelerations along gravity are the ones dropped). Trust < 1 (turning
      // without a known speed) pulls the input towards the current output instead.
      const S w_a = trust;
      // Low-pass of the specific force in the almost-inertial frame, the reading rotated
      // by the orientation at its instant (the middle of the step).
      Vec3<S> a_i = mid.rotate(a);
      if (trust < S(1)) a_i = s_.acc_lp_i.y + (a_i - s_.acc_lp_i.y) * trust;
      if (s_.startup_time_s < p_.tau_acc_s) {
        startupAverage(a_i, dt);
      } else {
        s_.acc_lp_i.step(c_.acc_lp, a_i);
      }
      // Its output suffices: a non-finite rate makes y non-finite in the same step
      // (y += v dt, dt > 0), and the start-up average sets the rate to 0. Tested through
      // |y|^2, which the tilt correction needs anyway (a non-finite y makes it non-finite;
      // a finite n2 also means a finite y): the test of y itself only runs when n2 is not
      // finite.
      S n2 = s_.acc_lp_i.y.squaredNorm();
      if (!(n2 <= sm::largest<S>()) && !s_.acc_lp_i.y.isFinite()) {
        s_.acc_lp_i.init(a_i);
        n2 = s_.acc_lp_i.y.squaredNorm();
      }
      // Tilt correction: make the filtered gravity direction v (in E') vertical. The
      // shortest arc from v/|v| to z is (1 + d, c) normalised, d = v.z/|v|,
      // c = (v.y, -v.x, 0)/|v|; scaled by |v| it is (|v| + v.z, v.y, -v.x, 0), whose norm
      // is sqrt(2 |v| (|v| + v.z)): one square root for |v|, one for the normalisation.
      // |v| = |y| (q_tilt is unit to rounding): taken from y, its square root runs
      // alongside the rotation instead of after it (this is the update's longest chain:
      // input -> a_i -> low-pass -> v -> two square roots and a division -> q_tilt, q_tg
      // -> magnetometer step).
      const Vec3<S>& y = s_.acc_lp_i.y;
      const Vec3<S> v = s_.q_tilt.rotate(y);
      s_.acc_lp2 = n2;  // the next update's tilt hold tests the same y
      Quat<S> tg_new = q_tg;  // corr * q_tg when the correction is applied
      if (n2 > S(0) && n2 <= sm::largest<S>()) {  // positive and finite
        const S n = sm::sqrt(n2);
        const S sum = n + v.z;
        const Quat<S>& t = s_.q_tilt;
        const Quat<S>& u = q_tg;
        Quat<S> corr, qt;
        if (sum > S(1e-6) * n) {  // quatFromTwoVectors' antiparallel limit, d > -0.999999
          const S inv = S(1) / sm::sqrt(S(2) * n * sum);
          corr = Quat<S>(sum * inv, v.y * inv, -v.x * inv, S(0));
          // corr * q_tilt and, as the new q_tilt * q_gyr, corr * (old q_tilt * q_gyr)
          // (unit to rounding: both factors are), corr.z = 0 written out, formed from the
          // unnormalised (sum, v.y, -v.x, 0) and scaled by inv afterwards, so that the
          // products run alongside the square root and the division.
          const S cw = sum, cx = v.y, cy = -v.x;
          qt = Quat<S>((cw * t.w - cx * t.x - cy * t.y) * inv, (cw * t.x + cx * t.w + cy * t.z) * inv,
                       (cw * t.y - cx * t.z + cy * t.w) * inv, (cw * t.z + cx * t.y - cy * t.x) * inv);
          tg_new = Quat<S>((cw * u.w - cx * u.x - cy * u.y) * inv, (cw * u.x + cx * u.w + cy * u.z) * inv,
                           (cw * u.y - cx * u.z + cy * u.w) * inv, (cw * u.z + cx * u.y - cy * u.x) * inv);
        } else {
          corr = quatFromTwoVectors(v * (S(1) / n), Vec3<S>(0, 0, 1));
          qt = corr * t;
          tg_new = Quat<S>(corr.w * u.w - corr.x * u.x - corr.y * u.y, corr.w * u.x + corr.x * u.w + corr.y * u.z,
                           corr.w * u.y - corr.x * u.z + corr.y * u.w, corr.w * u.z + corr.x * u.y - corr.y * u.x);
        }
        qt = qt.renormalized();
        {
          s_.q_tilt = qt;
          // Persistent correction = drift: feed the bias (the correction's rotation
          // vector, small angle, seen from the sensor frame).
          if (c_.inv_bias_tau > S(0) && !resting) {
            // theta_e = 2 (corr.x, corr.y, 0) taken back to the sensor frame, R(q_tg)^T theta_e,
            // with the 1/bias_tau_s folded in: conj(u) rotating (ex, ey, 0) by
            // theta + w t + u' x t, t = 2 u' x theta, u' = -(u.x, u.y, u.z), written out
            // with theta.z = 0 (29 operations instead of the 37 of the two matrix rows).
            const S ex = corr.x * (S(2) * c_.inv_bias_tau), ey = corr.y * (S(2) * c_.inv_bias_tau);
            const S ex2 = S(2) * ex, ey2 = S(2) * ey;
            const S tx = u.z * ey2, ty = -(u.z * ex2), tz = u.y * ex2 - u.x * ey2;
            s_.bias -= Vec3<S>((ex + u.w * tx) + (u.z * ty - u.y * tz), (ey + u.w * ty) + (u.x * tz - u.z * tx),
                               u.w * tz + (u.y * tx - u.x * ty));
          }
        }
      }
      s_.q_tg = tg_new;
      if (resting) s_.bias += (rest_.gyrLowPass() - s_.bias) * c_.k_rest;
      clampBias();
      unc_.step(dt, w_a);
    }
  }

  void updateMag(const S* mag) {
    if (!s_.initialised || mag == nullptr) return;
    // validMag with |m|^2 kept (|m| > 0 follows from |m|^2 > 0).
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    const S n2 = m.squaredNorm();
    if (!(n2 > S(0) && n2 < S(1e30))) return;
    const S n = sm::sqrt(n2);
    // Rotated by the orientation at the reading's instant, the middle of the last gyro
    // step (as the accelerometer, header), q_tg * conj(half_step): first back by the half
    // step in the sensor frame, m' = conj(h) m conj(h)* = m - h.w t + h.xyz x t with
    // t = 2 h.xyz x m (rotate() with the conjugate's signs written in), then by q_tg.
    // Two rotations cost what a product and a rotation do (two operations more), but the
    // first needs neither q_tg nor anything else the update's end produces, so only one
    // rotation follows the tilt correction on the update's longest chain (as before the
    // mid-step readings).
    const Quat<S>& hs = s_.half_step;
    const Vec3<S> hu(hs.x, hs.y, hs.z);
    const Vec3<S> ht = hu.cross(m) * S(2);
    const Vec3<S> me = s_.q_tg.rotate(m - ht * hs.w + hu.cross(ht));
    const S horiz2 = me.x * me.x + me.y * me.y;
    if (!(horiz2 > S(1e-6) * n2)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.common.max_dt_s) dt = p_.common.max_dt_s;
    if (!s_.heading_aligned) {
      // The measured heading, atan2(me.x, me.y), becomes the correction at once.
      setHeading(sm::atan2(me.x, me.y));
      s_.heading_aligned = true;
      mag_mon_.update(p_.mag, n, me.z / n, S(0), false);
      unc_.magAccepted();
      return;
    }
    const S f = mag_mon_.updateKnownParams(p_.mag, n, me.z / n, dt, s_.last_gyr2 > pc_.moving_rate2);
    if (!(f > S(0))) return;
    unc_.magAccepted();
    // err = wrap(measured - delta), measured = atan2(me.x, me.y): the angle from the
    // current heading direction (sin delta, cos delta) to (me.x, me.y).
    const S hw = s_.heading_w, hz = s_.heading_z;
    const S cd = hw * hw - hz * hz, sd = S(2) * hw * hz;
    const S err = atan2SmallAngle(me.x * cd - me.y * sd, me.y * cd + me.x * sd);
    S k;
    if (f == S(1)) {
      if (!sameStep(dt, cm_.dt)) {
        cm_.dt = dt;
        cm_.k = lowPassGain(p_.tau_mag_s, dt);
      }
      k = cm_.k;
    } else {
      k = lowPassGain(p_.tau_mag_s / f, dt);  // after a long rejection only
    }
    // delta += err * k: turn the heading quaternion by the step about z.
    S c, sn;
    halfAngleCosSin(err * k, &c, &sn);
    S w = hw * c - hz * sn, z = hw * sn + hz * c;
    const S e = w * w + z * z - S(1);
    const S inv = S(1) - e * (S(0.5) - S(0.375) * e);  // |e| ~ rounding: series of 1/sqrt
    w *= inv;
    z *= inv;
    if (w < S(0)) { w = -w; z = -z; }  // delta back into [-pi, pi], as wrapAngle did
    // Always finite, so stored without a test: hw, hz are (a unit quaternion), me is (|m|^2
    // < 1e30, q_tg unit), so err is in [-pi, pi], and k = 1 - exp(-dt / tau) in [0, 1]
    // for any dt >= 0 and tau (lowPassGain gives 1 for tau <= 0 or NaN, 0 for an infinite
    // tau / f).
    s_.heading_w = w;
    s_.heading_z = z;
    // The heading correction is not fed into the bias: magnetometer heading errors
    // (calibration, field gradients) are larger than what a gyro bias drifts.
  }

  void update(const S* gyr, const S* acc, const S* mag, S dt) {
    update(gyr, acc, dt);
    updateMag(mag);
  }

  Quat<S> quaternion() const {
    // (heading about z) * (q_tilt * q_gyr) written out: the heading quaternion has only w and z.
    // Both factors are unit to rounding (q_tg is formed afresh each update from the
    // renormalised q_tilt and q_gyr, the heading is renormalised where it changes), so the
    // product is too: no renormalisation per output.
    const Quat<S>& t = s_.q_tg;
    const S hw = s_.heading_w, hz = s_.heading_z;
    return Quat<S>(hw * t.w - hz * t.z, hw * t.x - hz * t.y, hw * t.y + hz * t.x, hw * t.z + hz * t.w);
  }
  // The heading correction delta (E' -> ENU about z), rad.
  S headingCorrectionRad() const { return S(2) * sm::atan2(s_.heading_z, s_.heading_w); }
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
  // Cold paths out of line (the first sample, the start-up average, a sample without a
  // usable accelerometer, a time step change): the per-sample path stays compact.
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void initialise(const Vec3<S>& g, const S* acc, S dt) {
    const Vec3<S> a = Vec3<S>::fromArray(acc);
    Quat<S> q;
    quatFromAccMag(a, static_cast<const Vec3<S>*>(nullptr), &q);
    s_.q_gyr = Quat<S>();
    s_.q_tilt = q;
    s_.q_tg = q;
    s_.up_body = q.rotateInverseUnitZ();
    updateCoefficients(dt);
    s_.acc_lp_i.init(a);
    s_.acc_lp2 = a.squaredNorm();
    s_.last_gyr2 = g.squaredNorm();
    s_.initialised = true;
  }
  // During the first tau_acc_s: the running mean of the accelerometer in I.
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void startupAverage(const Vec3<S>& a_i, S dt) {
    s_.startup_time_s += dt;
    s_.startup_count += S(1);
    s_.acc_lp_i.init(s_.acc_lp_i.y + (a_i - s_.acc_lp_i.y) * (S(1) / (s_.startup_count + S(1))));
  }
  // No accelerometer (clipped, invalid): the gyro step only; nothing confirms the hold any more.
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void gyroOnly(S dt) {
    s_.tilt_hold = false;
    tilt_rest_.reset();
    s_.q_tg = s_.q_tilt * s_.q_gyr;
    unc_.step(dt, S(0));
  }
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void updateCoefficients(S dt) {
    c_.dt = dt;
    c_.acc_lp.design(p_.tau_acc_s, dt);
    // common.h designs Butterworth damping (sqrt(2) wc dt = 2 zeta wc dt): rescale it.
    if (!c_.acc_lp.pass_through && p_.tau_acc_damping > S(0))
      c_.acc_lp.damp_dt *= p_.tau_acc_damping * S(1.41421356237);
    c_.hold_rate2 = p_.tilt_hold_rate_rad_s > S(0) ? p_.tilt_hold_rate_rad_s * p_.tilt_hold_rate_rad_s : S(0);
    c_.hold_cross2 = p_.tilt_hold_cross_axis * p_.tilt_hold_cross_axis;
    c_.k_rest = lowPassGain(p_.rest_bias_tau_s, dt);
    c_.inv_bias_tau = p_.bias_tau_s > S(0) ? S(1) / p_.bias_tau_s : S(0);
    pre_.design(&c_.pre, p_.common, dt);
    c_.rest.design(p_.rest, p_.common.gravity_mps2, dt);
  }
  void setHeading(S delta_rad) {
    s_.heading_w = sm::cos(S(0.5) * delta_rad);
    s_.heading_z = sm::sin(S(0.5) * delta_rad);
    if (s_.heading_w < S(0)) { s_.heading_w = -s_.heading_w; s_.heading_z = -s_.heading_z; }
  }
  void clampBias() {
    const S l = p_.bias_limit_rad_s;
    // |bias| <= limit: every component is inside the limit and finite (NaN fails the
    // test), so there is nothing to clamp (one test instead of three clamps and a check).
    if (s_.bias.squaredNorm() <= pc_.bias_limit2) return;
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
  TiltRestDetector<S> tilt_rest_;
  MagFieldMonitor<S> mag_mon_;
  UncertaintyTracker<S> unc_;
  MagCoefficients cm_;
  ParamCoefficients pc_;
};

}  // namespace orientation
}  // namespace imu_fusion
