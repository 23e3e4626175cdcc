// Magnetometer monitor of the portable orientation core: learns the undisturbed field's
// norm and dip angle and says when a reading departs from it (a magnet, steel nearby),
// accepting a new field once it stayed consistent during motion for long enough (a new
// place, not a passing magnet). A disturbance longer than mag_max_rejection_time_s is
// corrected again at a reduced gain, so that the heading cannot drift without bound.
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/orientation/low_pass.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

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

// The dip is kept as sin(dip) (the earth-frame vertical component of the unit field), so
// the hot path needs no asin.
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
  // One reading: norm |m|, sin_dip = m_earth.z / |m|, dt the time since the previous
  // reading, moving: the sensor is turning. Returns the factor by which the filter scales
  // its magnetometer gain: 0 rejects the reading, else 0 < f <= 1.
  S update(const MagRejectParams<S>& p, S norm_raw, S sin_dip_raw, S dt, bool moving) {
    age_s_ += dt;
    if (!have_ref_) return firstReading(norm_raw, sin_dip_raw);
    if (!c_.designedFor(p, dt)) c_.design(p, dt);
    // Low-pass the reading against sensor noise.
    norm_lp_ += (norm_raw - norm_lp_) * c_.k_current;
    sin_dip_lp_ += (sin_dip_raw - sin_dip_lp_) * c_.k_current;
    if (!(p.mag_norm_threshold > S(0))) { disturbed_ = false; return S(1); }
    // Disturbed: its norm or dip departs from the learned field.
    disturbed_ = departs(p, norm_lp_, sin_dip_lp_, ref_norm_, ref_sin_dip_, ref_cos2_dip_);
    if (disturbed_) return disturbedReading(p, norm_lp_, sin_dip_lp_, dt, moving);
    // Undisturbed: the reference follows it, the rejection time decays.
    const S k = c_.k_ref;
    setRef(ref_norm_ + (norm_lp_ - ref_norm_) * k, ref_sin_dip_ + (sin_dip_lp_ - ref_sin_dip_) * k);
    rejection_time_s_ -= dt * p.mag_rejection_factor;
    if (!(rejection_time_s_ > S(0))) rejection_time_s_ = S(0);
    have_candidate_ = false;
    return S(1);
  }
  bool disturbed() const { return disturbed_; }
  S referenceNorm() const { return ref_norm_; }

 private:
  // The low-pass gains for the reading interval, redesigned when the interval moves by
  // more than 1 % or a time constant changes.
  struct Coefficients {
    S dt = S(-1), tau_current = S(-1), tau_ref = S(-1);
    S k_current = S(0), k_ref = S(0), k_cand = S(0);
    bool designedFor(const MagRejectParams<S>& p, S dt_s) const {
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
  // A disturbed reading: follow it as a candidate new field; accept the candidate once it
  // stayed consistent during motion for long enough, else reject (or, after the longest
  // rejection, correct at a reduced gain).
  S disturbedReading(const MagRejectParams<S>& p, S norm, S sin_dip, S dt, bool moving) {
    if (!have_candidate_ || departs(p, norm, sin_dip, cand_norm_, cand_sin_dip_, S(1))) {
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
  // to cos(dip) * threshold (cos(dip) at least 0.2 near a vertical field); both sides
  // squared: |d sin| > thr * max(cos, 0.2)  <=>  d sin^2 > thr^2 * max(cos^2, 0.04).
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

}  // namespace orientation
}  // namespace imu_fusion
