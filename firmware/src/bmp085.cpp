#include "firmware/bmp085.h"

namespace firmware {

bool bmp085Compensate(const Bmp085Calibration& c, int32_t ut, int32_t up, int oss,
                      int32_t& t_decidegc, int32_t& p_pa) {
  // Temperature: B5 from UT and AC5, AC6, MC, MD.
  const int32_t x1t = ((ut - static_cast<int32_t>(c.ac6)) * static_cast<int32_t>(c.ac5)) >> 15;
  if (x1t + c.md == 0) return false;
  const int32_t x2t = (static_cast<int32_t>(c.mc) * 2048) / (x1t + c.md);
  const int32_t b5 = x1t + x2t;
  t_decidegc = (b5 + 8) >> 4;

  // Pressure: B3 and B4 from B6 = B5 - 4000, then p from UP.
  const int32_t b6 = b5 - 4000;
  int32_t x1 = (c.b2 * ((b6 * b6) >> 12)) >> 11;
  int32_t x2 = (c.ac2 * b6) >> 11;
  int32_t x3 = x1 + x2;
  const int32_t b3 = ((static_cast<int32_t>(c.ac1) * 4 + x3) * (1 << oss) + 2) / 4;
  x1 = (c.ac3 * b6) >> 13;
  x2 = (c.b1 * ((b6 * b6) >> 12)) >> 16;
  x3 = ((x1 + x2) + 2) >> 2;
  const uint32_t b4 = (static_cast<uint32_t>(c.ac4) * static_cast<uint32_t>(x3 + 32768)) >> 15;
  if (b4 == 0) return false;
  const uint32_t b7 = (static_cast<uint32_t>(up) - static_cast<uint32_t>(b3)) * (50000u >> oss);
  int32_t p = b7 < 0x80000000u ? static_cast<int32_t>((b7 * 2) / b4) : static_cast<int32_t>((b7 / b4) * 2);

  // Second-order correction.
  x1 = (p >> 8) * (p >> 8);
  x1 = (x1 * 3038) >> 16;
  x2 = (-7357 * p) >> 16;
  p_pa = p + ((x1 + x2 + 3791) >> 4);
  return true;
}

uint32_t bmp085PressureTimeUs(int oss) {
  static const uint32_t kTimes[4] = {4500, 7500, 13500, 25500};
  return kTimes[oss & 3];
}

SensorState Bmp085::init(I2cBus& bus, const Bmp085Config& config) {
  config_ = config;
  config_.oss &= 3;
  phase_ = Phase::kIdle;
  have_ut_ = false;
  // Identify the chip.
  uint8_t id = 0;
  const I2cResult r = bus.read(kAddress, kRegChipId, &id, 1);
  if (r != I2cResult::kOk) return state_ = probeFailure(r);
  if (id != kChipId) return state_ = SensorState::kError;
  state_ = SensorState::kConnected;

  // Calibration EEPROM: 22 bytes, AC1..MD; 0 and 0xFFFF mean a bad EEPROM read.
  uint8_t raw[22];
  if (bus.read(kAddress, kRegCalibration, raw, sizeof raw) != I2cResult::kOk) return state_ = SensorState::kError;
  uint16_t w[11];
  for (int i = 0; i < 11; ++i) {
    w[i] = static_cast<uint16_t>((raw[2 * i] << 8) | raw[2 * i + 1]);
    if (w[i] == 0 || w[i] == 0xFFFF) return state_ = SensorState::kError;
  }
  cal_.ac1 = static_cast<int16_t>(w[0]);
  cal_.ac2 = static_cast<int16_t>(w[1]);
  cal_.ac3 = static_cast<int16_t>(w[2]);
  cal_.ac4 = w[3];
  cal_.ac5 = w[4];
  cal_.ac6 = w[5];
  cal_.b1 = static_cast<int16_t>(w[6]);
  cal_.b2 = static_cast<int16_t>(w[7]);
  cal_.mb = static_cast<int16_t>(w[8]);
  cal_.mc = static_cast<int16_t>(w[9]);
  cal_.md = static_cast<int16_t>(w[10]);
  return state_ = SensorState::kConfigured;
}

bool Bmp085::start(I2cBus& bus, Phase phase, uint32_t now_us) {
  // Write the conversion command, remember when its result is due.
  const bool temperature = phase == Phase::kTemperature;
  const uint8_t cmd = temperature ? kCmdTemperature : static_cast<uint8_t>(kCmdPressure | (config_.oss << 6));
  if (bus.writeByte(kAddress, kRegControl, cmd) != I2cResult::kOk) {
    state_ = SensorState::kError;
    phase_ = Phase::kIdle;
    return false;
  }
  phase_ = phase;
  due_us_ = now_us + (temperature ? kBmp085TemperatureTimeUs : bmp085PressureTimeUs(config_.oss));
  return true;
}

int Bmp085::poll(I2cBus& bus, uint32_t now_us, int32_t& t_decidegc, int32_t& p_pa) {
  // Nothing running: a temperature first (pressure needs it), then pressures.
  if (phase_ == Phase::kIdle) return start(bus, have_ut_ ? Phase::kPressure : Phase::kTemperature, now_us) ? 0 : -1;
  if (elapsedUs(now_us, due_us_) < 0) return 0;

  uint8_t raw[3] = {0, 0, 0};
  const bool temperature = phase_ == Phase::kTemperature;
  if (bus.read(kAddress, kRegOutMsb, raw, temperature ? 2 : 3) != I2cResult::kOk) {
    state_ = SensorState::kError;
    phase_ = Phase::kIdle;
    return -1;
  }
  if (temperature) {
    // UT: 16 bits; go on with a pressure.
    ut_ = (raw[0] << 8) | raw[1];
    have_ut_ = true;
    last_ut_us_ = now_us;
    return start(bus, Phase::kPressure, now_us) ? 0 : -1;
  }
  // UP: 16 + oss bits; then the next conversion (a temperature when it is due).
  const int32_t up = ((raw[0] << 16) | (raw[1] << 8) | raw[2]) >> (8 - config_.oss);
  const bool need_ut = static_cast<uint32_t>(now_us - last_ut_us_) >= config_.temperature_period_us;
  if (!start(bus, need_ut ? Phase::kTemperature : Phase::kPressure, now_us)) return -1;
  if (!bmp085Compensate(cal_, ut_, up, config_.oss, t_decidegc, p_pa)) {
    state_ = SensorState::kError;
    return -1;
  }
  state_ = SensorState::kWorking;
  return 1;
}

}  // namespace firmware
