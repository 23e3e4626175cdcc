// The fixed input of the MCU image and of its host reference: a slice of a BROAD trial
// (gyro rad/s, accelerometer m/s^2, magnetometer uT) and a barometer/GPS sequence.
// The definitions are generated at build time by make_input.py into the build
// directory (never committed), from the data of ../shared/data.
#pragma once

#include <stdint.h>

namespace mcu {

struct AltEvent {
  enum Kind : uint32_t { kPressure = 0, kGps = 1 };
  uint32_t t_us;  // since the start of the sequence
  uint32_t kind;
  float a;  // pressure Pa | GPS altitude above MSL, m
  float b;  // temperature degC | GPS vertical variance, m^2
  float c;  // unused | HDOP
};

extern const uint32_t kImuSamples;
extern const float kImuRateHz;
extern const float kImu[][9];  // gyr[3] acc[3] mag[3] per sample
extern const uint32_t kAltEventCount;
extern const AltEvent kAltEvents[];

}  // namespace mcu
