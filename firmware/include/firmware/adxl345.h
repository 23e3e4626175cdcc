// ADXL345 accelerometer driver (register level, datasheet Rev. E): full resolution
// (3.9 mg/LSB in every range), +-16 g, output data rate from BW_RATE, FIFO bypassed
// (the loop reads the newest sample at its own 400 Hz) or streaming. PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/i2c_bus.h"
#include "firmware/sensor_state.h"

namespace firmware {

struct Adxl345Config {
  uint8_t rate_code = 0x0C;  // BW_RATE: 0x0C = 400 Hz output, 200 Hz bandwidth
  bool fifo_stream = false;  // false: FIFO bypassed
};

class Adxl345 {
 public:
  static constexpr uint8_t kAddress = 0x53;  // ALT ADDRESS pin low
  static constexpr uint8_t kDeviceId = 0xE5;
  static constexpr uint8_t kRegDevId = 0x00;
  static constexpr uint8_t kRegBwRate = 0x2C;
  static constexpr uint8_t kRegPowerCtl = 0x2D;
  static constexpr uint8_t kRegDataFormat = 0x31;
  static constexpr uint8_t kRegDataX0 = 0x32;
  static constexpr uint8_t kRegFifoCtl = 0x38;
  static constexpr uint8_t kPowerMeasure = 0x08;
  static constexpr uint8_t kFormatFullRes16g = 0x0B;  // FULL_RES | range +-16 g
  static constexpr uint8_t kFifoBypass = 0x00;
  static constexpr uint8_t kFifoStream = 0x80;

  // Checks DEVID, writes the configuration and reads it back.
  SensorState init(I2cBus& bus, const Adxl345Config& config = Adxl345Config());
  // The newest sample in counts (3.9 mg/LSB); false (state kError) when the read fails.
  bool read(I2cBus& bus, int16_t out[3]);
  SensorState state() const { return state_; }

 private:
  SensorState state_ = SensorState::kNotInitialised;
};

}  // namespace firmware
