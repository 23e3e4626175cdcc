// Plausibility checks of the sensor inputs, with an error code and a message.
//
// Every input of the altitude core passes through these before it touches the
// filter state, so a NaN or an absurd value can never reach the output.
#ifndef BARO_ALTITUDE_INPUT_CHECK_H
#define BARO_ALTITUDE_INPUT_CHECK_H

#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

enum class InputError : unsigned char {
  kNone = 0,
  kNotFinite,               // NaN or infinity
  kPressureNotPositive,     // zero or negative pressure
  kPressureOutOfRange,      // positive but outside [kMinPressurePa, kMaxPressurePa]
  kTemperatureOutOfRange,   // outside [kMinTemperatureC, kMaxTemperatureC]
  kAltitudeOutOfRange,      // outside [kMinAltitudeM, kMaxAltitudeM]
  kVarianceInvalid,         // variance NaN, or zero/negative where a value was promised
  kAccelerationOutOfRange,  // |a| above kMaxAccelerationMps2
  kTimeNotMonotonic,        // stamp not after the previous one of the same sensor (small step back)
  kTimeJumpedBack,          // stamp far behind the previous one: the caller should reset
  kStale,                   // measurement older than the filter by more than the allowed lag
  kNotReady,                // the estimator cannot use it yet (e.g. no reference)
};

// Limits of what a barometer/GPS on an RC aircraft can plausibly report.
constexpr double kMinPressurePa = 1000.0;     // about 31 km altitude
constexpr double kMaxPressurePa = 120000.0;   // well above any sea-level pressure
constexpr double kMinTemperatureC = -60.0;
constexpr double kMaxTemperatureC = 90.0;
constexpr double kMinAltitudeM = -1000.0;     // below the Dead Sea shore, with margin
constexpr double kMaxAltitudeM = 20000.0;
constexpr double kMaxAccelerationMps2 = 160.0;  // 16 g, an accelerometer's full scale

// A short, constant, human-readable description (no allocation).
inline const char* describe(InputError e) {
  switch (e) {
    case InputError::kNone: return "ok";
    case InputError::kNotFinite: return "value is NaN or infinite";
    case InputError::kPressureNotPositive: return "pressure is zero or negative";
    case InputError::kPressureOutOfRange: return "pressure outside 1000..120000 Pa";
    case InputError::kTemperatureOutOfRange: return "temperature outside -60..+90 degC";
    case InputError::kAltitudeOutOfRange: return "altitude outside -1000..20000 m";
    case InputError::kVarianceInvalid: return "variance is NaN or negative";
    case InputError::kAccelerationOutOfRange: return "acceleration above 160 m/s^2";
    case InputError::kTimeNotMonotonic: return "stamp not after the previous sample";
    case InputError::kTimeJumpedBack: return "stamp jumped back in time";
    case InputError::kStale: return "measurement older than the filter state";
    case InputError::kNotReady: return "estimator not ready for this input";
  }
  return "unknown error";
}

template <typename Scalar>
inline InputError checkPressure(Scalar pressure_pa) {
  if (!isFinite(pressure_pa)) return InputError::kNotFinite;
  if (!(pressure_pa > Scalar(0))) return InputError::kPressureNotPositive;
  if (pressure_pa < Scalar(kMinPressurePa) || pressure_pa > Scalar(kMaxPressurePa))
    return InputError::kPressureOutOfRange;
  return InputError::kNone;
}

template <typename Scalar>
inline InputError checkTemperature(Scalar temperature_c) {
  if (!isFinite(temperature_c)) return InputError::kNotFinite;
  if (temperature_c < Scalar(kMinTemperatureC) || temperature_c > Scalar(kMaxTemperatureC))
    return InputError::kTemperatureOutOfRange;
  return InputError::kNone;
}

template <typename Scalar>
inline InputError checkAltitude(Scalar altitude_m) {
  if (!isFinite(altitude_m)) return InputError::kNotFinite;
  if (altitude_m < Scalar(kMinAltitudeM) || altitude_m > Scalar(kMaxAltitudeM))
    return InputError::kAltitudeOutOfRange;
  return InputError::kNone;
}

// A variance below zero means "unknown" by convention of the core's API, so only
// NaN/inf are errors here; the caller substitutes its default for unknown.
template <typename Scalar>
inline InputError checkVarianceOrUnknown(Scalar variance) {
  if (!isFinite(variance)) return InputError::kVarianceInvalid;
  return InputError::kNone;
}

template <typename Scalar>
inline InputError checkAcceleration(Scalar accel_mps2) {
  if (!isFinite(accel_mps2)) return InputError::kNotFinite;
  if (scalarAbs(accel_mps2) > Scalar(kMaxAccelerationMps2)) return InputError::kAccelerationOutOfRange;
  return InputError::kNone;
}

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_INPUT_CHECK_H
