// BMP085 barometer driver (register level, datasheet Rev. 1.2): chip ID 0x55, the
// calibration EEPROM AC1..MD, temperature (UT) and pressure (UP, oversampling 0..3)
// conversions with the datasheet's conversion times, and its integer compensation
// to Pa and 0.1 degC. Non-blocking: poll() advances a small state machine from the
// loop, so a 25.5 ms conversion never stalls the 400 Hz loop. PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/clock.h"
#include "firmware/i2c_bus.h"
#include "firmware/sensor_state.h"

namespace firmware {

struct Bmp085Calibration {
  int16_t ac1, ac2, ac3;
  uint16_t ac4, ac5, ac6;
  int16_t b1, b2, mb, mc, md;
};

// Datasheet section 3.5: temperature in 0.1 degC and pressure in Pa from UT, UP.
// Returns false when the calibration would divide by zero.
bool bmp085Compensate(const Bmp085Calibration& cal, int32_t ut, int32_t up, int oss,
                      int32_t& t_decidegc, int32_t& p_pa);
// Conversion time of a pressure measurement at oversampling oss (0..3), microseconds.
uint32_t bmp085PressureTimeUs(int oss);
constexpr uint32_t kBmp085TemperatureTimeUs = 4500;

struct Bmp085Config {
  uint8_t oss = 3;                       // ultra high resolution, 25.5 ms
  uint32_t temperature_period_us = 1000000;  // a new UT at least this often
};

class Bmp085 {
 public:
  static constexpr uint8_t kAddress = 0x77;
  static constexpr uint8_t kChipId = 0x55;
  static constexpr uint8_t kRegChipId = 0xD0;
  static constexpr uint8_t kRegCalibration = 0xAA;  // 11 big-endian words, AC1..MD
  static constexpr uint8_t kRegControl = 0xF4;
  static constexpr uint8_t kRegOutMsb = 0xF6;
  static constexpr uint8_t kCmdTemperature = 0x2E;
  static constexpr uint8_t kCmdPressure = 0x34;  // | oss << 6

  // Checks the chip ID and reads the calibration (no word may be 0 or 0xFFFF).
  SensorState init(I2cBus& bus, const Bmp085Config& config = Bmp085Config());
  // Starts or finishes conversions due at now_us. Returns 1 with t/p filled when a
  // pressure was compensated, 0 while converting, -1 on a failed transfer (state kError).
  int poll(I2cBus& bus, uint32_t now_us, int32_t& t_decidegc, int32_t& p_pa);
  SensorState state() const { return state_; }
  const Bmp085Calibration& calibration() const { return cal_; }

 private:
  enum class Phase : uint8_t { kIdle, kTemperature, kPressure };
  bool start(I2cBus& bus, Phase phase, uint32_t now_us);

  SensorState state_ = SensorState::kNotInitialised;
  Bmp085Config config_;
  Bmp085Calibration cal_{};
  Phase phase_ = Phase::kIdle;
  uint32_t due_us_ = 0;
  uint32_t last_ut_us_ = 0;
  int32_t ut_ = 0;
  bool have_ut_ = false;
};

}  // namespace firmware
