// The altitude core: barometer reference and temperature compensation, the
// blend (Kalman by default, the thesis's HDOP-weighted average as an option),
// a barometer-only track for comparison, and the choice of source.
//
// Inputs are stamped in microseconds (int64) so that float on the MCU never
// holds an absolute time. Each add*() validates its input and returns
// InputError::kNone or the reason it was rejected; a rejected input leaves the
// state untouched. kTimeJumpedBack asks the caller to reset().
//
// Sources (Altitude.msg): kBlend when the barometer and the GPS are both being
// used, kBaroOnly (no GPS, or GPS ignored: gated out, or above the HDOP threshold
// in hdop mode), kGpsOnly (no barometer). Without a barometer both modes run the
// Kalman filter on the GPS alone.
#ifndef BARO_ALTITUDE_ALTITUDE_ESTIMATOR_H
#define BARO_ALTITUDE_ALTITUDE_ESTIMATOR_H

#include <stdint.h>

#include "baro_altitude/baro_reference.h"
#include "baro_altitude/hdop_weighted_blend.h"
#include "baro_altitude/input_check.h"
#include "baro_altitude/isa_atmosphere.h"
#include "baro_altitude/kalman_altitude.h"
#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

enum class BlendMode : unsigned char { kKalman = 0, kHdopWeighted = 1 };
enum class Source : unsigned char { kBlend = 0, kBaroOnly = 1, kGpsOnly = 2, kNone = 3 };

inline const char* describe(Source s) {
  switch (s) {
    case Source::kBlend: return "barometer + GPS blend";
    case Source::kBaroOnly: return "barometer only";
    case Source::kGpsOnly: return "GPS only";
    case Source::kNone: return "no altitude source";
  }
  return "unknown";
}

template <typename Scalar>
struct AltitudeEstimatorConfig {
  BlendMode mode = BlendMode::kKalman;
  BaroReferenceConfig<Scalar> reference;
  KalmanAltitudeConfig<Scalar> kalman;
  HdopBlendConfig<Scalar> hdop;
  Scalar temperature_coeff_pa_per_k = Scalar(0);  // p_corr = p - coeff (T - T_ref)
  Scalar temperature_ref_c = Scalar(25);
  Scalar gps_default_stddev_m = Scalar(5.0);      // when the fix carries no covariance
  Scalar gps_min_stddev_m = Scalar(0.3);          // floor on a reported vertical sigma
  Scalar baro_timeout_s = Scalar(1.0);
  Scalar gps_timeout_s = Scalar(3.0);
  Scalar imu_timeout_s = Scalar(0.2);
  Scalar gps_only_wait_s = Scalar(2.0);           // after the first fix, wait this long for a barometer
  Scalar gps_reference_timeout_s = Scalar(120.0);  // kGps: then fall back to reference_altitude_m
  // kGps: while the reference is provisional (fixes still averaging, or the fallback to
  // reference_altitude_m), the absolute level is a guess: its sigma is added to the
  // reported MSL variance, so that the step to the GPS level stays inside it. The
  // relative altitude and the vertical speed are not affected.
  Scalar provisional_reference_stddev_m = Scalar(1000.0);
  Scalar gps_reacquire_after_s = Scalar(10.0);   // GPS gated out this long in a row: trust it again
  Scalar max_measurement_lag_s = Scalar(1.0);     // older than the state by more: rejected as stale
  Scalar time_jump_back_s = Scalar(1.0);          // a stamp this far back: kTimeJumpedBack (the stack's policy)
  bool use_imu = false;
};

template <typename Scalar>
struct AltitudeSolution {
  bool valid = false;
  int64_t stamp_us = 0;
  Scalar altitude_msl_m = Scalar(0);
  Scalar altitude_msl_variance_m2 = Scalar(0);
  Scalar altitude_relative_m = Scalar(0);
  Scalar vertical_speed_mps = Scalar(0);
  Scalar vertical_speed_variance_m2ps2 = Scalar(0);
  Scalar baro_bias_m = Scalar(0);
  Scalar baro_bias_variance_m2 = Scalar(0);
  Source source = Source::kNone;
  unsigned gps_rejected_count = 0;
};

template <typename Scalar>
class AltitudeEstimator {
 public:
  explicit AltitudeEstimator(const AltitudeEstimatorConfig<Scalar>& config = AltitudeEstimatorConfig<Scalar>()) {
    setConfig(config);
  }

  // Takes effect immediately for gains; the reference settings matter at the next reset().
  void setConfig(const AltitudeEstimatorConfig<Scalar>& config) {
    config_ = config;
    fused_.setConfig(config.kalman);
    KalmanAltitudeConfig<Scalar> baro_only = config.kalman;
    baro_only.bias_noise_density = Scalar(0);  // no GPS: the bias is not observable, hold it at 0
    baro_only.bias_rate_noise_density = Scalar(0);
    baro_only.initial_bias_stddev_m = Scalar(0);
    baro_only.initial_bias_rate_stddev_mps = Scalar(0);
    baro_only.gps_error_tau_s = Scalar(0);  // never sees a fix
    baro_only_.setConfig(baro_only);
    HdopBlendConfig<Scalar> hdop = config.hdop;
    hdop.baro_stddev_m = config.kalman.baro_stddev_m;
    hdop_.setConfig(hdop);
    reference_.setConfig(config.reference);
  }
  const AltitudeEstimatorConfig<Scalar>& config() const { return config_; }

  void reset() {
    reference_.reset();
    fused_.reset();
    baro_only_.reset();
    hdop_.reset();
    have_time_ = have_temperature_ = have_baro_ = have_gps_ = have_accel_ = false;
    have_baro_used_ = have_gps_used_ = false;
    reference_fallback_ = false;
    bias_opened_ = false;
    last_pressure_us_ = last_temperature_us_ = last_gps_us_ = last_accel_us_ = 0;
    filter_us_ = baro_filter_us_ = now_us_ = first_input_us_ = 0;
    first_gps_us_ = last_baro_used_us_ = last_gps_used_us_ = first_rejection_us_ = 0;
    start_altitude_m_ = Scalar(0);
    output_sequence_ = baro_output_sequence_ = 0;
    last_gps_result_ = GpsUpdateResult::kInvalid;
    temperature_c_ = accel_up_mps2_ = last_pressure_pa_ = Scalar(0);
    last_gps_altitude_m_ = last_gps_variance_m2_ = Scalar(0);
    last_gps_hdop_ = Scalar(-1);
  }

  // ---- inputs ------------------------------------------------------------

  InputError addTemperature(int64_t t_us, Scalar temperature_c) {
    const InputError e = checkTemperature(temperature_c);
    if (e != InputError::kNone) return e;
    const InputError te = checkStamp(t_us, have_temperature_, last_temperature_us_);
    if (te != InputError::kNone) return te;
    last_temperature_us_ = t_us;
    temperature_c_ = temperature_c;
    have_temperature_ = true;
    touch(t_us);
    return InputError::kNone;
  }

  InputError addPressure(int64_t t_us, Scalar pressure_pa) {
    InputError e = checkPressure(pressure_pa);
    if (e != InputError::kNone) return e;
    e = checkStamp(t_us, have_baro_, last_pressure_us_);
    if (e != InputError::kNone) return e;
    const Scalar p = have_temperature_
                         ? isa::compensatePressure(pressure_pa, temperature_c_, config_.temperature_coeff_pa_per_k,
                                                   config_.temperature_ref_c)
                         : pressure_pa;
    e = checkPressure(p);  // a wild coefficient must not push the pressure below zero
    if (e != InputError::kNone) return e;
    if (reference_.pressureReady()) {
      // Reject an absurd altitude before anything is stored.
      e = checkAltitude(reference_.altitude(p));
      if (e != InputError::kNone) return e;
    }
    last_pressure_us_ = t_us;
    have_baro_ = true;
    last_pressure_pa_ = p;
    touch(t_us);

    if (!reference_.pressureReady()) {
      if (!reference_.addPressure(t_us, p, have_temperature_, temperature_c_)) return InputError::kNone;
      if (fused_.initialized()) {
        // Barometer arrived after the filter started on the GPS alone: its
        // reference is the filter's altitude now (wherever the aircraft is).
        reference_.setAltitude(fused_.altitude() - reference_.heightAboveReference(p));
      }
    }
    if (!reference_.altitudeReady() &&
        secondsBetween(first_input_us_, t_us) >= config_.gps_reference_timeout_s) {
      // kGps without good fixes for too long: keep the provisional altitude for good.
      reference_.setAltitude(config_.reference.reference_altitude_m);
      reference_fallback_ = true;
    }
    // kGps still averaging fixes: the provisional reference (reference_altitude_m)
    // gives barometer-only output relative to start until the GPS one is known.
    const Scalar h_baro = reference_.altitude(p);
    e = checkAltitude(h_baro);
    if (e != InputError::kNone) return e;

    // Barometer-only track.
    if (!baro_only_.initialized()) {
      baro_only_.initialize(h_baro, baroVariance());
    } else {
      baro_only_.predict(secondsBetween(baro_filter_us_, t_us), Scalar(0), false);
      baro_only_.updateBaro(h_baro);
    }
    baro_filter_us_ = t_us;
    ++baro_output_sequence_;

    // Fused.
    if (!fused_.initialized()) {
      fused_.initialize(h_baro, baroVariance());
      filter_us_ = t_us;
      start_altitude_m_ = h_baro;
    } else {
      e = advanceTo(t_us);
      if (e != InputError::kNone) return e;
      fused_.updateBaro(h_baro, t_us < filter_us_ ? secondsBetween(t_us, filter_us_) : Scalar(0));
    }
    if (have_gps_used_ && !bias_opened_) openBias();
    if (config_.mode == BlendMode::kHdopWeighted) {
      const bool gps_fresh = have_gps_ && referenceAllowsGps() &&
                             secondsBetween(last_gps_us_, t_us) <= config_.gps_timeout_s;
      const Scalar dt = hdop_.initialized() ? secondsBetween(last_baro_used_us_, t_us) : Scalar(0);
      hdop_.step(dt, h_baro, gps_fresh, last_gps_altitude_m_, last_gps_variance_m2_, last_gps_hdop_);
      if (hdop_.gpsUsedLastStep()) {
        last_gps_used_us_ = t_us;
        have_gps_used_ = true;
      }
    }
    last_baro_used_us_ = t_us;
    have_baro_used_ = true;
    ++output_sequence_;
    return InputError::kNone;
  }

  // GPS altitude above MSL; vertical_variance_m2 < 0 means unknown (default used);
  // hdop <= 0 or NaN means unknown (hdop mode then ignores the fix).
  InputError addGps(int64_t t_us, Scalar altitude_msl_m, Scalar vertical_variance_m2, Scalar hdop) {
    InputError e = checkAltitude(altitude_msl_m);
    if (e != InputError::kNone) return e;
    e = checkVarianceOrUnknown(vertical_variance_m2);
    if (e != InputError::kNone) return e;
    e = checkStamp(t_us, have_gps_, last_gps_us_);
    if (e != InputError::kNone) return e;
    Scalar var = vertical_variance_m2 < Scalar(0)
                     ? config_.gps_default_stddev_m * config_.gps_default_stddev_m
                     : vertical_variance_m2;
    var = clampMin(var, config_.gps_min_stddev_m * config_.gps_min_stddev_m);
    if (!have_gps_) first_gps_us_ = t_us;
    have_gps_ = true;
    last_gps_us_ = t_us;
    last_gps_altitude_m_ = altitude_msl_m;
    last_gps_variance_m2_ = var;
    last_gps_hdop_ = isFinite(hdop) && hdop > Scalar(0) ? hdop : Scalar(-1);
    touch(t_us);

    if (reference_.pressureReady() && !reference_.altitudeReady()) {
      // kGps: this fix goes into the reference average, not into the filter.
      const Scalar provisional_m = reference_.referenceAltitudeM();
      reference_.addGps(t_us, altitude_msl_m, var, last_pressure_pa_);
      if (reference_.altitudeReady()) shiftAltitude(reference_.referenceAltitudeM() - provisional_m);
      return InputError::kNone;
    }

    const bool baro_alive = have_baro_ && secondsBetween(last_pressure_us_, t_us) <= config_.baro_timeout_s;
    if (!fused_.initialized()) {
      // No barometer for gps_only_wait_s since the first fix: start on the GPS alone.
      if (!have_baro_ && secondsBetween(first_gps_us_, t_us) >= config_.gps_only_wait_s) {
        fused_.initialize(altitude_msl_m, var);
        filter_us_ = t_us;
        start_altitude_m_ = altitude_msl_m;
        markGpsUsed(t_us, GpsUpdateResult::kAccepted);
        ++output_sequence_;
      }
      return InputError::kNone;
    }
    e = advanceTo(t_us);
    if (e != InputError::kNone) return e;
    const bool force = fused_.consecutiveRejections() > 0 &&
                       secondsBetween(first_rejection_us_, t_us) >= config_.gps_reacquire_after_s;
    const Scalar lag_s = t_us < filter_us_ ? secondsBetween(t_us, filter_us_) : Scalar(0);
    last_gps_result_ = fused_.updateGps(altitude_msl_m, var, force, lag_s);
    if (last_gps_result_ == GpsUpdateResult::kRejected && fused_.consecutiveRejections() == 1)
      first_rejection_us_ = t_us;
    if (config_.mode == BlendMode::kKalman || !baro_alive) {
      if (last_gps_result_ == GpsUpdateResult::kAccepted || last_gps_result_ == GpsUpdateResult::kReacquired)
        markGpsUsed(t_us, last_gps_result_);
    }
    if (have_baro_used_ && !bias_opened_ &&
        (last_gps_result_ == GpsUpdateResult::kAccepted || last_gps_result_ == GpsUpdateResult::kReacquired))
      openBias();
    if (!baro_alive) ++output_sequence_;  // GPS-only: every fix is an output
    return InputError::kNone;
  }

  // Vertical acceleration, ENU up, gravity removed, m/s^2 (used when use_imu).
  InputError addVerticalAcceleration(int64_t t_us, Scalar accel_up_mps2) {
    InputError e = checkAcceleration(accel_up_mps2);
    if (e != InputError::kNone) return e;
    e = checkStamp(t_us, have_accel_, last_accel_us_);
    if (e != InputError::kNone) return e;
    if (!config_.use_imu) return InputError::kNotReady;
    if (fused_.initialized() && t_us > filter_us_) {
      e = advanceTo(t_us);  // integrates the previous sample's acceleration up to now
      if (e != InputError::kNone) return e;
    }
    last_accel_us_ = t_us;
    accel_up_mps2_ = accel_up_mps2;
    have_accel_ = true;
    touch(t_us);
    return InputError::kNone;
  }

  // ---- outputs -----------------------------------------------------------

  Source source() const {
    const bool baro = have_baro_used_ && secondsBetween(last_baro_used_us_, now_us_) <= config_.baro_timeout_s;
    const bool gps = have_gps_used_ && secondsBetween(last_gps_used_us_, now_us_) <= config_.gps_timeout_s;
    if (baro && gps) return Source::kBlend;
    if (baro) return Source::kBaroOnly;
    if (gps || (fused_.initialized() && have_gps_ && !have_baro_used_ &&
                secondsBetween(last_gps_us_, now_us_) <= config_.gps_timeout_s))
      return Source::kGpsOnly;
    return Source::kNone;
  }

  AltitudeSolution<Scalar> solution() const {
    AltitudeSolution<Scalar> s;
    s.source = source();
    s.valid = fused_.initialized() && s.source != Source::kNone;
    s.stamp_us = filter_us_;
    s.gps_rejected_count = fused_.rejectedCount();
    if (!fused_.initialized()) return s;
    const bool use_hdop = config_.mode == BlendMode::kHdopWeighted && hdop_.initialized() &&
                          s.source != Source::kGpsOnly;
    if (use_hdop) {
      s.altitude_msl_m = hdop_.altitude();
      s.altitude_msl_variance_m2 = hdop_.variance();
      s.vertical_speed_mps = hdop_.verticalSpeed();
      s.vertical_speed_variance_m2ps2 = hdop_.verticalSpeedVariance();
      s.stamp_us = last_baro_used_us_;
    } else {
      s.altitude_msl_m = fused_.altitude();
      s.altitude_msl_variance_m2 = fused_.variance(KalmanAltitude<Scalar>::kH);
      s.vertical_speed_mps = fused_.verticalSpeed();
      s.vertical_speed_variance_m2ps2 = fused_.variance(KalmanAltitude<Scalar>::kV);
    }
    s.baro_bias_m = fused_.baroBias();
    s.baro_bias_variance_m2 = fused_.variance(KalmanAltitude<Scalar>::kB);
    s.altitude_relative_m = s.altitude_msl_m - start_altitude_m_;
    s.altitude_msl_variance_m2 += provisionalReferenceVariance();
    return s;
  }

  // Barometer alone (through the same reference and compensation), for comparison.
  AltitudeSolution<Scalar> baroSolution() const {
    AltitudeSolution<Scalar> s;
    s.source = Source::kBaroOnly;
    s.valid = baro_only_.initialized();
    s.stamp_us = baro_filter_us_;
    if (!s.valid) return s;
    s.altitude_msl_m = baro_only_.altitude();
    s.altitude_msl_variance_m2 = baro_only_.variance(KalmanAltitude<Scalar>::kH);
    s.vertical_speed_mps = baro_only_.verticalSpeed();
    s.vertical_speed_variance_m2ps2 = baro_only_.variance(KalmanAltitude<Scalar>::kV);
    s.altitude_relative_m = s.altitude_msl_m - start_altitude_m_;
    s.altitude_msl_variance_m2 += provisionalReferenceVariance();
    return s;
  }

  // kGps with no averaged GPS reference yet (or given up on): the MSL level is a guess.
  bool referenceProvisional() const {
    return config_.reference.mode == ReferenceMode::kGps &&
           (reference_fallback_ || !reference_.altitudeReady());
  }

  // Incremented at every new fused (resp. barometer-only) output.
  unsigned outputSequence() const { return output_sequence_; }
  unsigned baroOutputSequence() const { return baro_output_sequence_; }

  const BaroReference<Scalar>& reference() const { return reference_; }
  bool referenceFallback() const { return reference_fallback_; }
  GpsUpdateResult lastGpsResult() const { return last_gps_result_; }
  const KalmanAltitude<Scalar>& kalman() const { return fused_; }
  Scalar startAltitude() const { return start_altitude_m_; }

 private:
  static Scalar secondsBetween(int64_t from_us, int64_t to_us) {
    return Scalar(to_us - from_us) * Scalar(1e-6);
  }
  Scalar baroVariance() const { return config_.kalman.baro_stddev_m * config_.kalman.baro_stddev_m; }

  InputError checkStamp(int64_t t_us, bool have_previous, int64_t previous_us) const {
    if (!have_previous || t_us > previous_us) return InputError::kNone;
    if (secondsBetween(t_us, previous_us) >= config_.time_jump_back_s) return InputError::kTimeJumpedBack;
    return InputError::kTimeNotMonotonic;
  }

  void touch(int64_t t_us) {
    if (!have_time_) first_input_us_ = t_us;
    if (!have_time_ || t_us > now_us_) now_us_ = t_us;
    have_time_ = true;
  }

  // Predict the fused filter to t (with the held IMU acceleration when fresh);
  // a measurement slightly older than the state is applied without prediction.
  InputError advanceTo(int64_t t_us) {
    if (t_us <= filter_us_) {
      return secondsBetween(t_us, filter_us_) <= config_.max_measurement_lag_s ? InputError::kNone
                                                                              : InputError::kStale;
    }
    const bool accel = config_.use_imu && have_accel_ &&
                       secondsBetween(last_accel_us_, t_us) <= config_.imu_timeout_s;
    fused_.predict(secondsBetween(filter_us_, t_us), accel_up_mps2_, accel);
    filter_us_ = t_us;
    return InputError::kNone;
  }

  Scalar provisionalReferenceVariance() const {
    if (!referenceProvisional()) return Scalar(0);
    return config_.provisional_reference_stddev_m * config_.provisional_reference_stddev_m;
  }

  // kGps: until the reference is averaged the GPS may not enter the blend.
  bool referenceAllowsGps() const {
    return !(reference_.pressureReady() && !reference_.altitudeReady());
  }

  // The reference altitude moved by delta (kGps reference done): move every
  // altitude with it; heights relative to start do not change.
  void shiftAltitude(Scalar delta_m) {
    fused_.shiftAltitude(delta_m);
    baro_only_.shiftAltitude(delta_m);
    hdop_.shiftAltitude(delta_m);
    start_altitude_m_ += delta_m;
  }

  // The GPS joins the barometer: open the bias so that the GPS can pull it. The
  // bias's level is as uncertain as the reference it was set against. kKnownAltitude:
  // the start altitude is given. kGps: the level IS the receiver's mean over the
  // reference window, and its error is correlated over minutes, so the next fixes
  // would say the same again while the filter counted them as new, white evidence.
  // Both open only the bias rate; the drift since the reference comes in through
  // bias_noise_density / bias_rate_noise_density, which is what the GPS then
  // corrects. Opening the level too handed the altitude to the GPS's mean error
  // (virtual board, known altitude: fused RMSE 0.11 -> 0.92 m with 10 m; the PX4
  // log, GPS reference: 0.55 -> 1.05 m against EKF2). kQnh: the level is the
  // weather's (a QNH is another place's, rounded to 1 hPa ~ 8 m), so the GPS gets
  // it with initial_bias_stddev_m.
  void openBias() {
    if (config_.reference.mode == ReferenceMode::kGps && !reference_fallback_) {
      fused_.openBiasAtGpsLevel(config_.kalman.initial_bias_rate_stddev_mps);
    } else {
      const Scalar level_stddev_m =
          config_.reference.mode == ReferenceMode::kQnh ? config_.kalman.initial_bias_stddev_m : Scalar(0);
      fused_.openBias(level_stddev_m, config_.kalman.initial_bias_rate_stddev_mps);
    }
    bias_opened_ = true;
  }

  void markGpsUsed(int64_t t_us, GpsUpdateResult r) {
    last_gps_result_ = r;
    last_gps_used_us_ = t_us;
    have_gps_used_ = true;
  }

  AltitudeEstimatorConfig<Scalar> config_;
  BaroReference<Scalar> reference_;
  KalmanAltitude<Scalar> fused_;
  KalmanAltitude<Scalar> baro_only_;
  HdopWeightedBlend<Scalar> hdop_;

  bool have_time_ = false, have_temperature_ = false, have_baro_ = false, have_gps_ = false, have_accel_ = false;
  bool have_baro_used_ = false, have_gps_used_ = false, reference_fallback_ = false, bias_opened_ = false;
  int64_t last_pressure_us_ = 0, last_temperature_us_ = 0, last_gps_us_ = 0, last_accel_us_ = 0;
  int64_t filter_us_ = 0, baro_filter_us_ = 0, now_us_ = 0, first_input_us_ = 0;
  int64_t first_gps_us_ = 0, last_baro_used_us_ = 0, last_gps_used_us_ = 0, first_rejection_us_ = 0;
  Scalar start_altitude_m_ = Scalar(0);
  unsigned output_sequence_ = 0, baro_output_sequence_ = 0;
  GpsUpdateResult last_gps_result_ = GpsUpdateResult::kInvalid;
  Scalar temperature_c_ = Scalar(0), accel_up_mps2_ = Scalar(0), last_pressure_pa_ = Scalar(0);
  Scalar last_gps_altitude_m_ = Scalar(0), last_gps_variance_m2_ = Scalar(0), last_gps_hdop_ = Scalar(-1);
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_ALTITUDE_ESTIMATOR_H
