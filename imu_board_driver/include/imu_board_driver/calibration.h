// Calibration of the board's raw counts into SI units (thesis 3.4, issue 2), and its
// loading from YAML or from a key -> values map (the driver node fills that map from
// ROS parameters with the same keys).
//
// For each 3-axis sensor:  si = axes( soft_iron * (gain .* (raw - offset_counts)) * scale )
//   - offset_counts: bias (accel/gyro) or hard-iron offset (mag), in counts;
//   - gain: per-axis gain correction (thesis 3.34), unitless, 1 by default;
//   - soft_iron: 3x3 row-major matrix (mag soft-iron correction), identity by default;
//   - scale: datasheet SI units per count;
//   - axes: signed permutation from the sensor's axes into imu_link.
// Barometer: p_corr_pa = p_pa - temperature_coefficient_pa_per_degc * (t_degc - t_ref).
//
// YAML schema (all keys optional, missing ones keep the defaults below):
//   calibration:
//     accel: {scale_mps2_per_count: 0.038245935, offset_counts: [0,0,0], gain: [1,1,1], axes: [x, y, z]}
//     gyro:  {scale_radps_per_count: 0.0012141420883438813, offset_counts: [0,0,0], gain: [1,1,1], axes: [x, y, z]}
//     mag:   {scale_tesla_per_count: 9.174311926605505e-08, offset_counts: [0,0,0],
//             soft_iron: [1,0,0, 0,1,0, 0,0,1], axes: [x, y, z]}
//     baro:  {temperature_coefficient_pa_per_degc: 0.0, reference_temperature_degc: 20.0}
// gain is accepted for mag and soft_iron for accel/gyro too (same formula).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace imu_board {

// Datasheet scales of the board's parts.
constexpr double kStandardGravityMps2 = 9.80665;
constexpr double kPi = 3.14159265358979323846;
// ADXL345 full resolution: 3.9 mg per LSB.
constexpr double kAccelScaleMps2PerCount = 0.0039 * kStandardGravityMps2;
// ITG-3200: 14.375 LSB per deg/s.
constexpr double kGyroScaleRadpsPerCount = (kPi / 180.0) / 14.375;
// HMC5883L gain setting 1: 1090 LSB per gauss, 1 gauss = 1e-4 tesla.
constexpr double kMagScaleTeslaPerCount = 1e-4 / 1090.0;
// BMP085 temperature field t is in 0.1 degC.
constexpr double kBaroTemperatureDegcPerCount = 0.1;

// out[i] = sign[i] * in[index[i]]: a signed permutation of the axes.
struct AxisMap {
  int index[3] = {0, 1, 2};
  int sign[3] = {1, 1, 1};

  void apply(const double in[3], double out[3]) const;
  // Parses three names like {"x", "-y", "-z"} ("+x" and upper case accepted): out axis i
  // takes sensor axis names[i]. False with a message unless a proper signed permutation.
  bool parse(const std::vector<std::string>& names, std::string& error);
  std::vector<std::string> names() const;
};

struct SensorCalibration {
  double scale = 1.0;                       // SI units per count
  double offset_counts[3] = {0, 0, 0};
  double gain[3] = {1, 1, 1};
  double soft_iron[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  AxisMap axes;

  // raw counts -> SI in imu_link.
  void apply(const double raw[3], double si[3]) const;
};

struct BoardCalibration {
  SensorCalibration accel;  // m/s^2
  SensorCalibration gyro;   // rad/s
  SensorCalibration mag;    // tesla
  double baro_temperature_coefficient_pa_per_degc = 0.0;
  double baro_reference_temperature_degc = 20.0;

  BoardCalibration();  // datasheet defaults above

  // Temperature-compensated pressure (Pa) from pressure (Pa) and temperature (degC).
  double compensatePressurePa(double p_pa, double t_degc) const;
};

// Keys of the map: "accel/scale_mps2_per_count", "accel/offset_counts", "accel/gain",
// "accel/soft_iron", "gyro/scale_radps_per_count", ..., "mag/scale_tesla_per_count",
// "baro/temperature_coefficient_pa_per_degc", "baro/reference_temperature_degc" in
// numbers (a scalar is a vector of one), "<sensor>/axes" in words.
struct CalibrationValues {
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, std::vector<std::string>> words;
};

// Every key above with its expected number of values (axes: 3 words).
struct CalibrationKey {
  const char* key;
  int count;
  bool words;
};
const std::vector<CalibrationKey>& calibrationKeys();

// Applies the given values over calibration (missing keys keep what is there) after
// checking all of them: unknown key, wrong length, NaN/inf, zero scale or gain,
// singular soft-iron, bad axes -> false, calibration untouched, error names the key.
bool loadCalibrationFromValues(const CalibrationValues& values, BoardCalibration& calibration,
                               std::string& error);
// Reads the "calibration:" mapping of a YAML file / YAML text (schema above).
bool loadCalibrationFromYaml(const std::string& path, BoardCalibration& calibration,
                             std::string& error);
bool loadCalibrationFromYamlString(const std::string& text, BoardCalibration& calibration,
                                   std::string& error);

}  // namespace imu_board
