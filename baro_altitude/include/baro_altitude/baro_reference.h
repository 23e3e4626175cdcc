// The barometer's reference level: which pressure corresponds to which altitude.
//
// Thesis 6.2: the sea-level pressure of the datasheet formula is only an estimate,
// so it is calibrated at start from a known altitude. Three ways here:
//   kKnownAltitude  average the pressure over the first averaging_time_s and call
//                   it reference_altitude_m (0 gives altitude relative to start)
//   kQnh            average likewise; the start altitude is the ISA altitude of
//                   that pressure against the given QNH
//   kGps            average likewise; the start altitude is the mean, over
//                   gps_reference_time_s of good fixes, of (GPS MSL altitude -
//                   barometric height above the start pressure), which stays
//                   right if the aircraft moves during the averaging. Until
//                   then reference_altitude_m serves as a provisional value.
// The reference temperature of the ISA formula is the standard temperature at
// the reference altitude, or the mean measured temperature over the averaging
// window when use_measured_temperature is set.
#ifndef BARO_ALTITUDE_BARO_REFERENCE_H
#define BARO_ALTITUDE_BARO_REFERENCE_H

#include <stdint.h>

#include "baro_altitude/isa_atmosphere.h"

namespace baro_altitude {

enum class ReferenceMode : unsigned char { kKnownAltitude = 0, kQnh = 1, kGps = 2 };

template <typename Scalar>
struct BaroReferenceConfig {
  ReferenceMode mode = ReferenceMode::kKnownAltitude;
  Scalar reference_altitude_m = Scalar(0);
  Scalar qnh_pa = Scalar(isa::kSeaLevelPressurePa);
  Scalar averaging_time_s = Scalar(2.0);
  Scalar gps_reference_time_s = Scalar(10.0);
  Scalar gps_reference_max_stddev_m = Scalar(10.0);  // fixes with a larger vertical sigma are not "good"
  bool use_measured_temperature = false;
};

template <typename Scalar>
class BaroReference {
 public:
  explicit BaroReference(const BaroReferenceConfig<Scalar>& config = BaroReferenceConfig<Scalar>())
      : config_(config) { reset(); }
  void setConfig(const BaroReferenceConfig<Scalar>& config) {
    config_ = config;
    if (!altitude_ready_) {  // the provisional reference follows the configuration
      reference_altitude_m_ = config_.reference_altitude_m;
      reference_temperature_k_ = isa::standardTemperatureK(config_.reference_altitude_m);
    }
  }
  const BaroReferenceConfig<Scalar>& config() const { return config_; }

  void reset() {
    pressure_sum_ = temperature_sum_ = gps_offset_sum_ = 0.0;
    pressure_count_ = temperature_count_ = gps_offset_count_ = 0;
    pressure_ready_ = altitude_ready_ = false;
    reference_pressure_pa_ = Scalar(isa::kSeaLevelPressurePa);
    reference_altitude_m_ = config_.reference_altitude_m;
    reference_temperature_k_ = isa::standardTemperatureK(config_.reference_altitude_m);
  }

  // Feed a (temperature-compensated) pressure sample. Returns true once the
  // reference pressure is known (from then on samples are ignored here).
  bool addPressure(int64_t t_us, Scalar pressure_pa, bool have_temperature, Scalar temperature_c) {
    if (pressure_ready_) return true;
    if (pressure_count_ == 0) first_pressure_us_ = t_us;
    // Sums in double: on the MCU this is a handful of samples, and float sums of
    // ~1e5 Pa lose the centimetres we are after.
    pressure_sum_ += static_cast<double>(pressure_pa);
    ++pressure_count_;
    if (have_temperature) {
      temperature_sum_ += static_cast<double>(temperature_c);
      ++temperature_count_;
    }
    const Scalar elapsed_s = Scalar(t_us - first_pressure_us_) * Scalar(1e-6);
    if (elapsed_s < config_.averaging_time_s) return false;
    reference_pressure_pa_ = Scalar(pressure_sum_ / pressure_count_);
    pressure_ready_ = true;
    if (config_.mode == ReferenceMode::kKnownAltitude) {
      setAltitude(config_.reference_altitude_m);
    } else if (config_.mode == ReferenceMode::kQnh) {
      setAltitude(isa::altitudeFromQnh(reference_pressure_pa_, config_.qnh_pa));
    }
    return true;
  }

  // GPS mode: one fix (MSL altitude, vertical variance) with the latest compensated pressure.
  void addGps(int64_t t_us, Scalar gps_altitude_m, Scalar variance_m2, Scalar pressure_pa) {
    if (!pressure_ready_ || altitude_ready_ || config_.mode != ReferenceMode::kGps) return;
    const Scalar max_sd = config_.gps_reference_max_stddev_m;
    if (!(variance_m2 <= max_sd * max_sd)) return;
    if (gps_offset_count_ == 0) first_gps_us_ = t_us;
    gps_offset_sum_ += static_cast<double>(gps_altitude_m - heightAboveReference(pressure_pa));
    ++gps_offset_count_;
    const Scalar elapsed_s = Scalar(t_us - first_gps_us_) * Scalar(1e-6);
    if (elapsed_s >= config_.gps_reference_time_s) setAltitude(Scalar(gps_offset_sum_ / gps_offset_count_));
  }

  // Set the altitude of the reference pressure directly (fallbacks, late barometer).
  void setAltitude(Scalar altitude_m) {
    reference_altitude_m_ = altitude_m;
    if (config_.use_measured_temperature && temperature_count_ > 0) {
      reference_temperature_k_ = Scalar(temperature_sum_ / temperature_count_ + isa::kCelsiusToKelvin);
    } else {
      reference_temperature_k_ = isa::standardTemperatureK(altitude_m);
    }
    altitude_ready_ = true;
  }

  bool pressureReady() const { return pressure_ready_; }
  bool altitudeReady() const { return altitude_ready_; }
  Scalar referencePressurePa() const { return reference_pressure_pa_; }
  Scalar referenceAltitudeM() const { return reference_altitude_m_; }
  Scalar referenceTemperatureK() const { return reference_temperature_k_; }
  unsigned gpsFixesAveraged() const { return gps_offset_count_; }

  // Height of pressure p above the reference level (valid once pressureReady()).
  Scalar heightAboveReference(Scalar pressure_pa) const {
    return isa::altitudeFromPressure(pressure_pa, reference_pressure_pa_, Scalar(0), reference_temperature_k_);
  }
  // Altitude MSL of pressure p (valid once altitudeReady()).
  Scalar altitude(Scalar pressure_pa) const { return reference_altitude_m_ + heightAboveReference(pressure_pa); }

 private:
  BaroReferenceConfig<Scalar> config_;
  double pressure_sum_, temperature_sum_, gps_offset_sum_;
  unsigned pressure_count_, temperature_count_, gps_offset_count_;
  int64_t first_pressure_us_ = 0, first_gps_us_ = 0;
  bool pressure_ready_, altitude_ready_;
  Scalar reference_pressure_pa_, reference_altitude_m_, reference_temperature_k_;
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_BARO_REFERENCE_H
