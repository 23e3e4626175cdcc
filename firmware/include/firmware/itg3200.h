// ITG-3200 gyroscope driver (register level, datasheet PS-ITG-3200A-00-01.4): WHO_AM_I,
// FS_SEL = 3 (+-2000 deg/s, 14.375 LSB per deg/s, the only range the chip specifies),
// the digital low-pass filter, the sample-rate divider, the PLL clock, and its die
// temperature. PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/i2c_bus.h"
#include "firmware/sensor_state.h"

namespace firmware {

struct Itg3200Config {
  uint8_t dlpf_cfg = 1;    // DLPF_CFG: 1 = 188 Hz bandwidth, 1 kHz internal rate
  uint8_t smplrt_div = 0;  // output rate = internal rate / (div + 1): 1 kHz, read at 400 Hz
};

struct Itg3200Sample {
  int16_t rate[3];        // counts, 14.375 LSB per deg/s
  int16_t temperature_raw;
  // Die temperature, 0.1 degC: 35 degC + (raw + 13200) / 280 LSB per degC.
  int32_t temperatureDecidegc() const { return 350 + ((temperature_raw + 13200) * 10) / 280; }
};

class Itg3200 {
 public:
  static constexpr uint8_t kAddress = 0x68;  // AD0 low
  static constexpr uint8_t kRegWhoAmI = 0x00;
  static constexpr uint8_t kRegSmplrtDiv = 0x15;
  static constexpr uint8_t kRegDlpfFs = 0x16;
  static constexpr uint8_t kRegTempOutH = 0x1B;
  static constexpr uint8_t kRegPwrMgm = 0x3E;
  static constexpr uint8_t kFsSel2000 = 0x18;  // FS_SEL = 3 in bits 4:3
  static constexpr uint8_t kClkPllX = 0x01;    // PLL with the X gyro as reference

  SensorState init(I2cBus& bus, const Itg3200Config& config = Itg3200Config());
  // Temperature and the three rates in one burst; false (state kError) on failure.
  bool read(I2cBus& bus, Itg3200Sample& out);
  SensorState state() const { return state_; }

 private:
  SensorState state_ = SensorState::kNotInitialised;
};

}  // namespace firmware
