// The thesis's altitude blend (section 5.1): "a weighted average that takes into
// account the GPS's current HDOP, the pressure sensor's measurement and the
// previous value". The thesis gives no formula beyond that sentence and the
// HDOP threshold above which GPS altitude is not trusted (section 6.2, figure 33),
// so this is the direct reading of it, evaluated at every barometer sample:
//
//   h_k = (w_prev * h_{k-1} + w_baro * h_baro + w_gps * h_gps) / (w_prev + w_baro + w_gps)
//   w_gps = gps_weight / HDOP^2   if a GPS fix younger than the timeout has HDOP <= threshold
//         = 0                     otherwise
//
// Weights are constants from the configuration; 1/HDOP^2 makes the GPS weight
// proportional to its inverse variance for a fixed range error. The vertical speed
// is the smoothed difference of successive outputs. The variance is propagated as
// for a weighted mean of independent inputs. It has the lag and the GPS noise
// of a fixed-weight average; the Kalman mode is the default for that reason.
#ifndef BARO_ALTITUDE_HDOP_WEIGHTED_BLEND_H
#define BARO_ALTITUDE_HDOP_WEIGHTED_BLEND_H

#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

template <typename Scalar>
struct HdopBlendConfig {
  Scalar hdop_threshold = Scalar(2.5);  // GPS ignored above this HDOP
  Scalar previous_weight = Scalar(4.0);
  Scalar baro_weight = Scalar(1.0);
  Scalar gps_weight = Scalar(1.0);      // times 1/HDOP^2
  Scalar speed_smoothing = Scalar(0.9);  // exponential smoothing of the vertical speed, 0..1
  Scalar baro_stddev_m = Scalar(0.5);
};

template <typename Scalar>
class HdopWeightedBlend {
 public:
  explicit HdopWeightedBlend(const HdopBlendConfig<Scalar>& config = HdopBlendConfig<Scalar>())
      : config_(config) {}
  void setConfig(const HdopBlendConfig<Scalar>& config) { config_ = config; }
  void reset() { initialized_ = false; gps_used_ = false; }
  bool initialized() const { return initialized_; }
  void shiftAltitude(Scalar delta_m) { altitude_m_ += delta_m; }

  void initialize(Scalar altitude_m, Scalar variance_m2) {
    altitude_m_ = altitude_m;
    variance_m2_ = variance_m2;
    speed_mps_ = Scalar(0);
    speed_variance_ = variance_m2;
    initialized_ = true;
  }

  // Weight the GPS term would get for this HDOP (0 above the threshold or invalid).
  Scalar gpsWeight(Scalar hdop) const {
    if (!isFinite(hdop) || !(hdop > Scalar(0)) || hdop > config_.hdop_threshold) return Scalar(0);
    return config_.gps_weight / (hdop * hdop);
  }

  // One blend step at a barometer sample. have_gps: a fresh fix is available.
  // dt_s is the time since the previous step (for the vertical speed).
  void step(Scalar dt_s, Scalar baro_altitude_m, bool have_gps, Scalar gps_altitude_m,
            Scalar gps_variance_m2, Scalar hdop) {
    if (!initialized_) {
      initialize(baro_altitude_m, config_.baro_stddev_m * config_.baro_stddev_m);
      return;
    }
    const Scalar wp = config_.previous_weight, wb = config_.baro_weight;
    const Scalar wg = have_gps ? gpsWeight(hdop) : Scalar(0);
    gps_used_ = wg > Scalar(0);
    const Scalar w = wp + wb + wg;
    const Scalar prev = altitude_m_;
    altitude_m_ = (wp * prev + wb * baro_altitude_m + (gps_used_ ? wg * gps_altitude_m : Scalar(0))) / w;
    const Scalar rb = config_.baro_stddev_m * config_.baro_stddev_m;
    variance_m2_ = (wp * wp * variance_m2_ + wb * wb * rb + (gps_used_ ? wg * wg * gps_variance_m2 : Scalar(0))) / (w * w);
    if (dt_s > Scalar(0)) {
      const Scalar a = config_.speed_smoothing;
      const Scalar raw = (altitude_m_ - prev) / dt_s;
      speed_mps_ = a * speed_mps_ + (Scalar(1) - a) * raw;
      speed_variance_ = Scalar(2) * variance_m2_ / (dt_s * dt_s) * (Scalar(1) - a) / (Scalar(1) + a);
    }
  }

  Scalar altitude() const { return altitude_m_; }
  Scalar variance() const { return variance_m2_; }
  Scalar verticalSpeed() const { return speed_mps_; }
  Scalar verticalSpeedVariance() const { return speed_variance_; }
  bool gpsUsedLastStep() const { return gps_used_; }

 private:
  HdopBlendConfig<Scalar> config_;
  bool initialized_ = false;
  bool gps_used_ = false;
  Scalar altitude_m_ = Scalar(0);
  Scalar variance_m2_ = Scalar(0);
  Scalar speed_mps_ = Scalar(0);
  Scalar speed_variance_ = Scalar(0);
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_HDOP_WEIGHTED_BLEND_H
