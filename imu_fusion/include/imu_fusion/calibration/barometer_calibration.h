// Barometer calibration: the temperature coefficient of the pressure reading from a
// warm-up recording with the board still at constant altitude (the thesis's heating
// problem, 6.2), and the sea-level reference pressure (QNH) from a known altitude.
// The driver compensates p_corr = p - coefficient * (t - reference_temperature).
#pragma once

#include <string>
#include <vector>

namespace imu_fusion {
namespace calibration {

struct BaroTemperatureFit {
  bool ok = false;
  std::string error;
  double coefficient_pa_per_degc = 0.0;  // slope of p over t
  double pressure_at_reference_pa = 0.0; // fitted p at the reference temperature
  double reference_temperature_degc = 20.0;
  double r_squared = 0.0;                // share of the pressure variance the line explains
  double residual_std_pa = 0.0;
  double temperature_span_degc = 0.0;    // max - min temperature of the recording
  std::size_t samples = 0;
  double trend_pa_per_s = 0.0;           // weather trend fitted beside it (0 without)
};

// Least squares p = p_ref + coefficient (t - reference) + trend (time - mean time): the
// weather's pressure change during the warm-up taken apart from the temperature's (the
// warm-up is not linear in time). Errors as below, plus a temperature that rose too
// nearly in step with time (|correlation| above max_correlation) to tell the two apart.
BaroTemperatureFit fitBaroTemperatureAndTrend(const std::vector<double>& pressure_pa,
                                              const std::vector<double>& temperature_degc,
                                              const std::vector<double>& time_s, double reference_degc,
                                              double min_span_degc = 1.0, double max_correlation = 0.995,
                                              std::size_t min_samples = 10);

// Least-squares line p = p_ref + coefficient (t - reference). Errors: fewer than
// min_samples samples, lengths differ, non-finite values, or a temperature span below
// min_span_degc (the board did not warm up: the slope would be noise).
BaroTemperatureFit fitBaroTemperatureCoefficient(const std::vector<double>& pressure_pa,
                                                 const std::vector<double>& temperature_degc,
                                                 double reference_temperature_degc = 20.0,
                                                 double min_span_degc = 1.0,
                                                 std::size_t min_samples = 20);

// ISA troposphere (the BMP085 datasheet's formula, inverted): the sea-level pressure
// that makes p_pa read altitude_m. NaN when p_pa is outside 10..120 kPa or altitude_m
// outside -500..11000 m.
double seaLevelPressurePa(double p_pa, double altitude_m);
// Altitude of p_pa for a sea-level pressure (same formula), m.
double pressureAltitudeM(double p_pa, double sea_level_pa);

}  // namespace calibration
}  // namespace imu_fusion
