// Mahony's nonlinear complementary filter with PI feedback, in the structure of the
// thesis (eqs. 3.12-3.18), plus what the thesis found it needed (3.3) and what makes it
// robust:
//   - a larger PI gain during fast rotation (fast_rotation_threshold_rad_s/_factor),
//   - anti-windup: the integral (the negated gyro bias estimate) is bounded and only
//     integrates while the accelerometer is trusted,
//   - rigid-body (lever arm) and coordinated-turn acceleration removal (common.h),
//   - aligned start from the first accelerometer (+ magnetometer) reading,
//   - the magnetometer corrects heading only (its error is projected on the vertical),
//   - accelerometer down-weighting while |a| is far from g, magnetometer rejection while
//     its norm or dip departs from the learned field,
//   - gyro bias learned directly from the resting gyro (rest detection),
//   - a temporary gain boost after a long accelerometer rejection (quick recovery).
//
// The thesis's global frame has x north and z up (NWU); the filter keeps that frame
// internally, so eqs. 3.12-3.15 appear as written (their typos q0 + q2, q2 + q3 fixed
// to products), and quaternion() returns the sensor-to-ENU orientation.
// The thesis sums the error per sample (Ki sum e); here the integral is Ki * integral
// of e dt so the gain does not depend on the sample rate (Ki_thesis = Ki * T_sample).
//
// Speed (the same maths, fewer operations): the gains and squared thresholds are designed
// once per time step change (Coefficients); the heading-only magnetometer error is
// written in closed form (its projection on the vertical is -h_y * b_xy, so eq. 3.13's
// reference field in the sensor frame is not needed), and the quaternion is renormalised
// by a series instead of sqrt and division while its norm is within 1e-4 of 1.
// What depends on the parameters only (squared input limits and rate thresholds, the
// fast-rotation gains, the integral's bound squared, the heading-only switch) is designed
// in setParams() (ParamCoefficients, VQF's params/coefficients split); the integral is
// clamped only when |I|^2 exceeds its bound squared (never, in normal operation); |m|^2
// of the validity test is reused for |m|, and h_y, h_z are scaled by 1/|m| once each.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/common.h"
#include "imu_fusion/orientation/quaternion.h"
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
  // 1: the magnetometer corrects heading only (a magnet cannot tilt); 0: thesis's full
  // 3-axis magnetometer error.
  S mag_heading_only = S(1);
  // At rest the bias estimate follows the low-passed gyro with this time constant, s.
  S rest_bias_tau_s = S(3.0);
  // After the accelerometer was rejected for longer than recovery_trigger_s, kp is
  // multiplied by up to recovery_factor, decaying over recovery_time_s.
  S recovery_trigger_s = S(1.0);
  S recovery_factor = S(5.0);
  S recovery_time_s = S(2.0);

  CommonParams<S> common;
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
    common.visit(v);
    rest.visit(v);
    mag.visit(v);
    uncertainty.visit(v);
  }
};

template <typename S>
class Mahony {
 public:
  using Scalar = S;
  using Params = MahonyParams<S>;
  struct State {
    Quat<S> q_nwu;              // sensor-to-NWU orientation
    Vec3<S> integral;           // Ki * integral(e): the negated gyro bias, rad/s
    Vec3<S> mag_error;          // last magnetometer error (for the combined update)
    S acc_weight = S(1);        // accelerometer weight of the last step
    S rejected_time_s = S(0);   // how long the accelerometer has been rejected
    S boost_remaining_s = S(0); // recovery boost time left
    S time_since_mag_s = S(0);  // gyro time since the last magnetometer reading
    S last_gyr2 = S(0);         // |gyro|^2 of the last step (updateMag's gains and motion test)
    bool initialised = false;
    bool heading_aligned = false;
  };

  // Per-step constants, designed when dt changes by more than 1 % or params are set.
  struct Coefficients {
    S dt = S(-1);
    S k_rest = S(0);
    AccelPreprocessorCoefficients<S> pre;
    RestCoefficients<S> rest;
    // accelNormWeight's bands in m/s^2 (| |a| - g | compared without dividing by g).
    S full_band = S(0), zero_band = S(0), inv_band_width = S(0);
    bool band_ok = false;  // zero band above the full band
    S integral_acc_band = S(0);
  };
  // Constants that depend on the parameters only, designed when they are set (so also
  // valid for updateMag() before the next update).
  struct ParamCoefficients {
    S integral_rate2 = S(0);
    // |omega|^2 above which the PI gains grow (infinite when disabled) and above which
    // the sensor counts as moving for the magnetometer's new-field test.
    S fast_rate2 = S(0), moving_rate2 = S(0);
    // The PI gains during fast rotation (kp and ki times fast_rotation_factor).
    S kp_fast = S(0), ki_fast = S(0);
    // integral_limit_rad_s^2 (-1 for a negative limit): |I|^2 within it needs no clamp.
    S integral_limit2 = S(-1);
    bool heading_only = true;  // mag_heading_only > 0.5
    InputLimits<S> lim;
    void design(const Params& p) {
      integral_rate2 = p.integral_max_rate_rad_s * p.integral_max_rate_rad_s;
      const S t = p.fast_rotation_threshold_rad_s;
      fast_rate2 = t > S(0) ? t * t : S(HUGE_VAL);
      moving_rate2 = p.mag.mag_new_field_min_rate_rad_s * p.mag.mag_new_field_min_rate_rad_s;
      kp_fast = p.kp * p.fast_rotation_factor;
      ki_fast = p.ki * p.fast_rotation_factor;
      const S l = p.integral_limit_rad_s;
      integral_limit2 = l >= S(0) ? l * l : S(-1);
      heading_only = p.mag_heading_only > S(0.5);
      lim.design(p.common);
    }
  };

  explicit Mahony(const Params& p = Params()) : p_(p) { pc_.design(p_); reset(); }
  void setParams(const Params& p) {
    p_ = p;
    pc_.design(p_);
    c_.dt = S(-1);
    mag_mon_.paramsChanged();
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
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    if (!s_.heading_aligned && !alignHeading(mag)) return;
    S dt = s_.time_since_mag_s;
    s_.time_since_mag_s = S(0);
    if (dt > p_.common.max_dt_s) dt = p_.common.max_dt_s;
    Vec3<S> e;
    const S rate = p_.mag.mag_new_field_min_rate_rad_s;
    const Quat<S>& q = s_.q_nwu;
    const S q_products[4] = {q.x * q.x, q.z * q.z, q.y * q.z, q.w * q.x};
    if (!magError(m, m.squaredNorm(), dt, q.rotateInverseUnitZ(), s_.last_gyr2 > rate * rate, q_products, &e) ||
        !(dt > S(0)))
      return;
    const S gain = gainFactor();
    applyCorrection(e * (p_.kp * gain * p_.mag_gain_factor), e * (p_.ki * gain * p_.mag_gain_factor), dt);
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
  // The per-sample path. Everything that is rare (the first sample, a new time step or
  // parameter set, the heading alignment) is out of line so that the common path stays
  // one straight block; the thresholds it compares against are squared once per
  // parameter set (Coefficients); |omega|^2 is computed once and shared by the gyro
  // check, the integral's rate condition, the fast-rotation gain and the magnetometer
  // monitor's motion test.
  void step(const S* gyr_in, const S* acc_in, const S* mag_in, S dt) {
    // dt positive, finite and clamped, the gyro valid (common.h); validAcc against the
    // squared limit (NaN fails the comparison, and the limit is finite, so Inf fails it too).
    const Vec3<S> g = Vec3<S>::fromArray(gyr_in);
    S g2;
    bool new_step;
    if (!acceptStepAndGyro(&dt, p_.common.max_dt_s, c_.dt, pc_.lim, g, &g2, &new_step)) return;
    const Vec3<S> acc_raw = Vec3<S>::fromArray(acc_in);
    const bool acc_ok = pc_.lim.accOk(acc_raw.squaredNorm());
    // validMag, keeping |m|^2 for the magnetometer error.
    S m2 = S(0);
    bool mag_ok = false;
    if (mag_in != nullptr) {
      m2 = Vec3<S>::fromArray(mag_in).squaredNorm();
      mag_ok = m2 > S(0) && m2 < S(1e30);
    }
    if (!s_.initialised) {
      if (acc_ok) initialise(g2, acc_in, mag_ok ? mag_in : nullptr);
      return;  // start with the first valid accelerometer sample
    }
    if (new_step) updateCoefficients(dt);
    s_.last_gyr2 = g2;
    s_.time_since_mag_s += dt;
    const Quat<S>& q = s_.q_nwu;
    // Estimated direction of gravity (up) in the sensor frame, eq. 3.14.
    // (rotateInverseUnitZ written out: four of its products serve the magnetometer's h_y.)
    const S xx = q.x * q.x, zz = q.z * q.z, yz = q.y * q.z, wx = q.w * q.x;
    const Vec3<S> v(S(2) * (q.x * q.z - q.w * q.y), S(2) * (yz + wx), ((q.w * q.w - xx) - q.y * q.y) + zz);
    const S q_products[4] = {xx, zz, yz, wx};
    // The magnetometer first: its error lies on the loop-carried chain q -> h_y -> sqrt
    // -> q' (the longest of the update), so it should start before the accelerometer's
    // work, which can then overlap it. The gyro-time bookkeeping of the uncertainty
    // model comes first so that an accepted reading still leaves the heading age at 0.
    unc_.advance(dt);
    // Heading-only magnetometer error e_m = v * (hb * fm) (see magError), kept apart
    // from e: its quaternion-rate term needs no vector (below). Full 3-axis mode: em_full.
    S hb = S(0), fm = S(0);
    Vec3<S> em_full;
    if (mag_ok) {
      const Vec3<S> m = Vec3<S>::fromArray(mag_in);
      if (s_.heading_aligned || alignHeading(mag_in)) {
        const S dt_m = s_.time_since_mag_s;
        s_.time_since_mag_s = S(0);
        Vec3<S> em;
        S f = S(0);
        if (magError(m, m2, dt_m, v, g2 > pc_.moving_rate2, q_products, &em, &hb, &f)) {
          if (pc_.heading_only) fm = f * p_.mag_gain_factor;
          else em_full = em * p_.mag_gain_factor;
        }
      }
    }
    Vec3<S> e;
    S w_a = S(0);
    bool gentle = false;
    if (acc_ok) {
      S trust = S(1);
      const Vec3<S> a = pre_.apply(p_.common, c_.pre, g, acc_raw, v, dt, &trust);
      S a2;
      const bool resting = rest_.update(c_.rest, g, a, dt, &a2);
      const S n = sm::sqrt(a2);
      if (n > S(1e-3)) {
        // accelNormWeight with the bands in m/s^2.
        const S dev = sm::fabs(n - p_.common.gravity_mps2);
        S weight = S(1);
        if (dev > c_.full_band) weight = (dev >= c_.zero_band || !c_.band_ok) ? S(0) : (c_.zero_band - dev) * c_.inv_band_width;
        w_a = weight * trust;
        gentle = g2 < pc_.integral_rate2 && dev < c_.integral_acc_band;
        e = a.cross(v) * (w_a / n);  // eq. 3.15, accelerometer part: (a / |a|) x v times w_a
      }
      if (resting) {
        // At rest the gyro reads its bias: the integral (= -bias) follows it directly.
        s_.integral += (-rest_.gyrLowPass() - s_.integral) * c_.k_rest;
        if (!(s_.integral.squaredNorm() <= pc_.integral_limit2)) clampIntegral();
      }
    }
    // Recovery after a long rejection.
    if (w_a < S(0.5)) {
      s_.rejected_time_s += dt;
    } else {
      if (s_.rejected_time_s > p_.recovery_trigger_s) s_.boost_remaining_s = p_.recovery_time_s;
      s_.rejected_time_s = S(0);
    }
    s_.acc_weight = w_a;
    unc_.accWeight(dt, w_a);
    if (!pc_.heading_only) e += em_full;

    const bool fast = g2 > pc_.fast_rate2;
    S kp = fast ? pc_.kp_fast : p_.kp;
    const S ki = fast ? pc_.ki_fast : p_.ki;
    if (s_.boost_remaining_s > S(0)) {
      kp *= S(1) + (p_.recovery_factor - S(1)) * (s_.boost_remaining_s / p_.recovery_time_s);
      s_.boost_remaining_s -= dt;
    }
    // Eq. 3.17 (integral with anti-windup) and 3.16: omega' = g + kp e + I_new. The
    // integral's increment ki dt e folds into the error's gain while the bound is not
    // hit (I_new = I + ki dt e exactly): omega' = (g + I) + (kp + ki dt) e, so the sum
    // g + I does not wait for the error. When the bound clips, omega' = (g + I_new) + kp e.
    Vec3<S> i_step = s_.integral;
    S k_e = kp;
    if (gentle) {
      const Vec3<S> free = s_.integral + (e + v * (hb * fm)) * (ki * dt);
      s_.integral = free;
      // |free| within the bound: no component clips (the common case, one test).
      if (free.squaredNorm() <= pc_.integral_limit2) {
        k_e = kp + ki * dt;
      } else {
        clampIntegral();
        if (s_.integral.x == free.x && s_.integral.y == free.y && s_.integral.z == free.z) k_e = kp + ki * dt;
        else i_step = s_.integral;
      }
    }
    // Eq. 3.18, q' = q + dt/2 q (0, omega'), split along omega' = b + k_e (e + v hb fm)
    // with b = g + I: the vector part w = (b + k_e e) dt/2 needs nothing from the
    // magnetometer, and since q (0, v) = (0, z) q = (-q_z, -q_y, q_x, q_w) for the unit q
    // (v = R^T z), the heading-only magnetometer term is that quaternion times one
    // scalar. This is the same q', rounded differently, with the loop-carried chain
    // q -> h_z -> sqrt -> q' shortened by the vector steps that no longer follow the
    // square root.
    const S h = S(0.5) * dt;
    const Vec3<S> w = (g + i_step) * h + e * (k_e * h);
    const S t = hb * (fm * (k_e * h));
    const Quat<S> qn((q.w + (-q.x * w.x - q.y * w.y - q.z * w.z)) - t * q.z,
                     (q.x + (q.w * w.x + q.y * w.z - q.z * w.y)) - t * q.y,
                     (q.y + (q.w * w.y - q.x * w.z + q.z * w.x)) + t * q.x,
                     (q.z + (q.w * w.z + q.x * w.y - q.y * w.x)) + t * q.w);
    // renormalized() never returns a non-finite quaternion (a NaN or Inf step falls back
    // to normalized(), which gives the identity), so no further test is needed.
    s_.q_nwu = qn.renormalized();
  }

#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void initialise(S g2, const S* acc_in, const S* mag_in) {
    const Vec3<S> a = Vec3<S>::fromArray(acc_in);
    const bool mag_ok = mag_in != nullptr;
    const Vec3<S> m = mag_ok ? Vec3<S>::fromArray(mag_in) : Vec3<S>();
    Quat<S> q_enu;
    quatFromAccMag(a, mag_ok ? &m : nullptr, &q_enu);
    s_.q_nwu = nwuFromEnu(q_enu);
    s_.initialised = true;
    s_.heading_aligned = mag_ok;
    if (mag_ok) {
      const Vec3<S> h = s_.q_nwu.rotate(m.normalized());
      mag_mon_.update(p_.mag, m.norm(), h.z, S(0), false);
      unc_.magAccepted();
    }
    s_.last_gyr2 = g2;
  }

  // Magnetometer error (eqs. 3.12, 3.13, 3.15), heading-only when configured, zero when
  // the reading is rejected. Returns false for an unusable reading. `up`: the earth's z
  // axis in the sensor frame (eq. 3.14's v for the current q).
  // In heading-only mode the error is up * (hb * f) with hb = -h_y b_xy and f the
  // monitor's factor; step() takes hb and f (when given) to apply it in quaternion form.
  // m_norm2: |m_raw|^2 (known from the validity test).
  IMU_FUSION_HOT_BLOCK bool magError(const Vec3<S>& m_raw, S m_norm2, S dt, const Vec3<S>& up, bool moving,
                                      const S* q_products, Vec3<S>* e_out, S* hb_out = nullptr,
                                      S* f_out = nullptr) {
    // |m|^2 > 0 (validMag), so n > 0.
    const S n = sm::sqrt(m_norm2);
    const S inv_n = S(1) / n;
    const Quat<S>& q = s_.q_nwu;
    const S q0 = q.w, q1 = q.x, q2 = q.y, q3 = q.z;
    // Eq. 3.12: the field in the earth frame h = R m and its reference (north, up)
    // components. h_z is the third row of R (= up, eq. 3.14) times m; for the unit m
    // and orthonormal R, h_x^2 + h_y^2 = 1 - h_z^2, so h_x is not needed (clamped at 0
    // against rounding when the field is vertical).
    // Both from the raw reading, scaled once by 1/|m| (2/|m| for h_y: the factor 2 of
    // eq. 3.12's second row).
    const Vec3<S>& r = m_raw;
    // q_products: q1^2, q3^2, q2 q3, q0 q1 (step() has them from up).
    const S q11 = q_products[0], q33 = q_products[1], q23 = q_products[2], q01 = q_products[3];
    const S hy = (r.x * (q1 * q2 + q0 * q3) + (r.y * (S(0.5) - (q11 + q33)) + r.z * (q23 - q01))) * (S(2) * inv_n);
    const S hz = r.dot(up) * inv_n;
    const S f = mag_mon_.updateKnownParams(p_.mag, n, hz, dt, moving);
    if (!(f > S(0))) { *e_out = Vec3<S>(); return true; }
    unc_.magAccepted();
    const S bxy2 = S(1) - hz * hz;
    const S bxy = sm::sqrt(bxy2 > S(0) ? bxy2 : S(0));
    const S bz = hz;
    if (pc_.heading_only) {
      // e = m x w (eq. 3.15) with m = R^T h and w = R^T b (eq. 3.13, b = (bxy, 0, bz)) is
      // R^T (h x b); its component along up = R^T z is (h x b).z = -hy * bxy, so the
      // heading-only error up * (e . up) needs neither w nor the cross product.
      const S hb = -hy * bxy;
      if (hb_out != nullptr) { *hb_out = hb; *f_out = f; }
      *e_out = up * (hb * f);
      return true;
    }
    // Eq. 3.13: the reference field seen from the sensor.
    const S wx = S(2) * (bxy * (S(0.5) - q2 * q2 - q3 * q3) + bz * (q1 * q3 - q0 * q2));
    const S wy = S(2) * (bxy * (q1 * q2 - q0 * q3) + bz * (q0 * q1 + q2 * q3));
    const S wz = S(2) * (bxy * (q0 * q2 + q1 * q3) + bz * (S(0.5) - q1 * q1 - q2 * q2));
    const Vec3<S> m = m_raw * inv_n;
    const Vec3<S> e(m.y * wz - m.z * wy, m.z * wx - m.x * wz, m.x * wy - m.y * wx);  // eq. 3.15
    *e_out = e * f;
    return true;
  }

  // A filter started without a magnetometer turns to the magnetic heading at the first
  // usable reading instead of converging for seconds. Returns true when the reading may
  // be used as a correction (false right after the alignment). Called only while the
  // heading is not aligned yet.
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  bool alignHeading(const S* mag) {
    const Vec3<S> m = Vec3<S>::fromArray(mag);
    Quat<S> q_enu = quaternion();
    const Vec3<S> me = q_enu.rotate(m);
    if (!(me.x * me.x + me.y * me.y > S(0))) return false;
    q_enu = (Quat<S>::aboutZ(sm::atan2(me.x, me.y)) * q_enu).normalized();
    s_.q_nwu = nwuFromEnu(q_enu);
    s_.heading_aligned = true;
    s_.time_since_mag_s = S(0);
    const Vec3<S> h = s_.q_nwu.rotate(m.normalized());
    mag_mon_.update(p_.mag, m.norm(), h.z, S(0), false);
    unc_.magAccepted();
    return false;
  }

  S gainFactor() const {
    const S t = p_.fast_rotation_threshold_rad_s;
    return (t > S(0) && s_.last_gyr2 > t * t) ? p_.fast_rotation_factor : S(1);
  }

  void applyCorrection(const Vec3<S>& p_term, const Vec3<S>& i_term, S dt) {
    s_.integral += i_term * dt;
    clampIntegral();
    const Quat<S> dq = Quat<S>::fromRotationVectorFast(p_term * dt);
    const Quat<S> qn = (s_.q_nwu * dq).renormalized();
    if (qn.isFinite()) s_.q_nwu = qn;
  }

#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void updateCoefficients(S dt) {
    c_.dt = dt;
    c_.k_rest = lowPassGain(p_.rest_bias_tau_s, dt);
    pre_.design(&c_.pre, p_.common, dt);
    c_.rest.design(p_.rest, p_.common.gravity_mps2, dt);
    const S g = p_.common.gravity_mps2;
    c_.full_band = p_.acc_full_weight_band * g;
    c_.zero_band = p_.acc_zero_weight_band * g;
    c_.band_ok = p_.acc_zero_weight_band > p_.acc_full_weight_band;
    c_.inv_band_width = c_.band_ok ? S(1) / (c_.zero_band - c_.full_band) : S(0);
    c_.integral_acc_band = p_.integral_acc_band * g;
  }

  void clampIntegral() {
    const S l = p_.integral_limit_rad_s;
    s_.integral.x = clampValue(s_.integral.x, -l, l);
    s_.integral.y = clampValue(s_.integral.y, -l, l);
    s_.integral.z = clampValue(s_.integral.z, -l, l);
    if (!s_.integral.isFinite()) s_.integral = Vec3<S>();
  }

  Params p_;
  State s_;
  AccelPreprocessor<S> pre_;
  RestDetector<S> rest_;
  MagFieldMonitor<S> mag_mon_;
  UncertaintyTracker<S> unc_;
  Coefficients c_;
  ParamCoefficients pc_;
};

}  // namespace orientation
}  // namespace imu_fusion
