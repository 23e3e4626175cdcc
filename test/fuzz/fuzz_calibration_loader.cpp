// libFuzzer target: arbitrary text as a calibration YAML file through imu_board_core's
// loader (loadCalibrationFromYamlString, the code behind the driver's
// ~calibration_file). Checks, besides the sanitizers:
// - no exception escapes (yaml-cpp throws; the loader must turn that into an error);
// - a refused file leaves the calibration exactly as it was and says why;
// - an accepted one holds only what calibration.h promises: finite numbers, non-zero
//   scales and gains, a signed permutation of the axes, a non-singular soft-iron
//   matrix; applying it to any finite raw sample gives finite SI values, and
//   compensatePressurePa stays finite.
// Every object is local to one call: no state leaks from one input to the next.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "imu_board_driver/calibration.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

bool same(const imu_board::SensorCalibration& a, const imu_board::SensorCalibration& b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

double determinant3(const double m[9]) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

void checkSensor(const imu_board::SensorCalibration& s) {
  require(std::isfinite(s.scale) && s.scale != 0.0);
  int seen = 0;
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(s.offset_counts[i]));
    require(std::isfinite(s.gain[i]) && s.gain[i] != 0.0);
    require(s.axes.index[i] >= 0 && s.axes.index[i] <= 2);
    require(s.axes.sign[i] == 1 || s.axes.sign[i] == -1);
    seen |= 1 << s.axes.index[i];
  }
  require(seen == 7);
  for (double v : s.soft_iron) require(std::isfinite(v));
  require(determinant3(s.soft_iron) != 0.0);
  // Raw counts the board can send (16-bit sensors) give finite SI values.
  for (double raw_value : {0.0, 1.0, -32768.0, 32767.0}) {
    const double raw[3] = {raw_value, -raw_value, raw_value};
    double si[3];
    s.apply(raw, si);
    for (double v : si) require(std::isfinite(v));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const imu_board::BoardCalibration defaults;
  imu_board::BoardCalibration calibration;
  std::string error;
  bool ok = false;
  try {
    ok = imu_board::loadCalibrationFromYamlString(text, calibration, error);
  } catch (...) {
    std::abort();  // the driver would die on a bad file
  }
  if (!ok) {
    require(!error.empty());
    require(same(calibration.accel, defaults.accel) && same(calibration.gyro, defaults.gyro) &&
            same(calibration.mag, defaults.mag));
    require(calibration.baro_temperature_coefficient_pa_per_degc ==
                defaults.baro_temperature_coefficient_pa_per_degc &&
            calibration.baro_reference_temperature_degc ==
                defaults.baro_reference_temperature_degc);
    return 0;
  }
  checkSensor(calibration.accel);
  checkSensor(calibration.gyro);
  checkSensor(calibration.mag);
  require(std::isfinite(calibration.baro_temperature_coefficient_pa_per_degc));
  require(std::isfinite(calibration.baro_reference_temperature_degc));
  require(std::isfinite(calibration.compensatePressurePa(101325.0, 25.0)));
  return 0;
}
