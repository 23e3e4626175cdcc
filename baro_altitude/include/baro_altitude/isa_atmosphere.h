// Pressure <-> altitude in the International Standard Atmosphere (ISO 2533)
// troposphere, relative to a reference level.
//
// In the troposphere the temperature falls linearly with height, T(h) = T_ref - L (h - h_ref),
// and hydrostatic balance with the ideal gas law integrates to
//
//     h = h_ref + (T_ref / L) * (1 - (p / p_ref)^(R L / (g0 M)))
//
// with L = 0.0065 K/m, R = 8.31432 J/(mol K), g0 = 9.80665 m/s^2,
// M = 0.0289644 kg/mol, so the exponent is 0.190263. T_ref is the air temperature
// at the reference level in kelvin: the ISA value 288.15 K - L h_ref by default, or
// a measured air temperature ("temperature-aware": a 10 K warmer day stretches
// every height difference by 10/288 = 3.5 %). Against QNH (the pressure reduced
// to mean sea level by the ISA) the reference is h_ref = 0, p_ref = QNH, T_ref = 288.15 K.
#ifndef BARO_ALTITUDE_ISA_ATMOSPHERE_H
#define BARO_ALTITUDE_ISA_ATMOSPHERE_H

#include "baro_altitude/scalar_math.h"

namespace baro_altitude {
namespace isa {

constexpr double kSeaLevelTemperatureK = 288.15;
constexpr double kSeaLevelPressurePa = 101325.0;
constexpr double kLapseRateKpm = 0.0065;
constexpr double kGasConstant = 8.31432;     // J/(mol K), as in the ISA / US Standard Atmosphere 1976
constexpr double kGravity = 9.80665;         // m/s^2
constexpr double kMolarMassAir = 0.0289644;  // kg/mol
constexpr double kExponent = kGasConstant * kLapseRateKpm / (kGravity * kMolarMassAir);  // 0.190263
constexpr double kCelsiusToKelvin = 273.15;

// ISA temperature at an altitude (troposphere), K.
template <typename Scalar>
inline Scalar standardTemperatureK(Scalar altitude_m) {
  return Scalar(kSeaLevelTemperatureK) - Scalar(kLapseRateKpm) * altitude_m;
}

// Altitude of pressure p given the reference (p_ref at h_ref with air temperature T_ref).
template <typename Scalar>
inline Scalar altitudeFromPressure(Scalar pressure_pa, Scalar reference_pressure_pa,
                                   Scalar reference_altitude_m, Scalar reference_temperature_k) {
  const Scalar ratio = pressure_pa / reference_pressure_pa;
  return reference_altitude_m + (reference_temperature_k / Scalar(kLapseRateKpm)) *
                                    (Scalar(1) - scalarPow(ratio, Scalar(kExponent)));
}

// Inverse: the pressure at altitude h for the same reference.
template <typename Scalar>
inline Scalar pressureFromAltitude(Scalar altitude_m, Scalar reference_pressure_pa,
                                   Scalar reference_altitude_m, Scalar reference_temperature_k) {
  const Scalar base = Scalar(1) - Scalar(kLapseRateKpm) * (altitude_m - reference_altitude_m) /
                                      reference_temperature_k;
  return reference_pressure_pa * scalarPow(base, Scalar(1.0 / kExponent));
}

// Altitude above mean sea level from QNH (ISA sea-level temperature by definition of QNH).
template <typename Scalar>
inline Scalar altitudeFromQnh(Scalar pressure_pa, Scalar qnh_pa) {
  return altitudeFromPressure(pressure_pa, qnh_pa, Scalar(0), Scalar(kSeaLevelTemperatureK));
}

// Barometer temperature compensation from calibration: the sensor reads too low
// (or high) by coeff Pa per kelvin away from the calibration temperature.
template <typename Scalar>
inline Scalar compensatePressure(Scalar pressure_pa, Scalar temperature_c, Scalar coeff_pa_per_k,
                                 Scalar reference_temperature_c) {
  return pressure_pa - coeff_pa_per_k * (temperature_c - reference_temperature_c);
}

}  // namespace isa
}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_ISA_ATMOSPHERE_H
