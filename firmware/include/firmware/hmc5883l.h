// HMC5883L magnetometer driver (register level, datasheet Rev. E): identification
// 'H43', the positive-bias self-test, continuous measurement at 75 Hz, gain 1
// (1090 LSB/gauss), and the data-ready bit of the status register. PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/clock.h"
#include "firmware/i2c_bus.h"
#include "firmware/sensor_state.h"

namespace firmware {

struct Hmc5883lConfig {
  bool self_test = true;    // run the positive-bias self-test in init()
  uint8_t config_a = 0x18;  // 1 sample averaged, 75 Hz output, normal measurement
  uint8_t config_b = 0x20;  // gain 1: 1090 LSB/gauss, +-1.3 gauss
};

class Hmc5883l {
 public:
  static constexpr uint8_t kAddress = 0x1E;
  static constexpr uint8_t kRegConfigA = 0x00;
  static constexpr uint8_t kRegConfigB = 0x01;
  static constexpr uint8_t kRegMode = 0x02;
  static constexpr uint8_t kRegDataXMsb = 0x03;  // X, Z, Y (datasheet order)
  static constexpr uint8_t kRegStatus = 0x09;
  static constexpr uint8_t kRegIdA = 0x0A;
  static constexpr uint8_t kModeContinuous = 0x00;
  static constexpr uint8_t kModeSingle = 0x01;
  static constexpr uint8_t kStatusReady = 0x01;
  static constexpr int16_t kOverflow = -4096;
  // Self-test (datasheet "Self Test Operation"): 8 samples, 15 Hz, positive bias, gain 5
  // (390 LSB/gauss); each axis must read 243..575 counts.
  static constexpr uint8_t kSelfTestConfigA = 0x71;
  static constexpr uint8_t kSelfTestConfigB = 0xA0;
  static constexpr int16_t kSelfTestLow = 243;
  static constexpr int16_t kSelfTestHigh = 575;

  SensorState init(I2cBus& bus, Clock& clock, const Hmc5883lConfig& config = Hmc5883lConfig());
  // Reads the status; when a new measurement is ready, the counts in x, y, z order.
  // Returns 1 for a new reading, 0 for none yet, -1 on a failed read (state kError) or
  // an overflowed axis (reading dropped, counted).
  int poll(I2cBus& bus, int16_t out[3]);
  SensorState state() const { return state_; }
  bool selfTestPassed() const { return self_test_passed_; }
  uint32_t overflows() const { return overflows_; }

 private:
  I2cResult readXyz(I2cBus& bus, int16_t out[3]);
  bool selfTest(I2cBus& bus, Clock& clock);

  SensorState state_ = SensorState::kNotInitialised;
  bool self_test_passed_ = false;
  uint32_t overflows_ = 0;
};

}  // namespace firmware
