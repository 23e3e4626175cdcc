#include "firmware/hmc5883l.h"

namespace firmware {

SensorState Hmc5883l::init(I2cBus& bus, Clock& clock, const Hmc5883lConfig& c) {
  // Identification registers A, B, C hold 'H', '4', '3'.
  uint8_t id[3] = {0, 0, 0};
  const I2cResult r = bus.read(kAddress, kRegIdA, id, 3);
  if (r != I2cResult::kOk) return state_ = probeFailure(r);
  if (id[0] != 'H' || id[1] != '4' || id[2] != '3') return state_ = SensorState::kError;
  state_ = SensorState::kConnected;

  if (c.self_test && !selfTest(bus, clock)) return state_ = SensorState::kError;

  // Normal measurement: rate, gain, continuous mode; read back.
  if (bus.writeByte(kAddress, kRegConfigA, c.config_a) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegConfigB, c.config_b) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegMode, kModeContinuous) != I2cResult::kOk)
    return state_ = SensorState::kError;
  uint8_t back[3] = {0, 0, 0};
  if (bus.read(kAddress, kRegConfigA, back, 3) != I2cResult::kOk) return state_ = SensorState::kError;
  if (back[0] != c.config_a || back[1] != c.config_b || (back[2] & 0x03) != kModeContinuous)
    return state_ = SensorState::kError;
  return state_ = SensorState::kConfigured;
}

I2cResult Hmc5883l::readXyz(I2cBus& bus, int16_t out[3]) {
  // Six data registers in the chip's X, Z, Y order.
  uint8_t raw[6];
  const I2cResult r = bus.read(kAddress, kRegDataXMsb, raw, sizeof raw);
  if (r != I2cResult::kOk) return r;
  out[0] = be16(raw);
  out[1] = be16(raw + 4);
  out[2] = be16(raw + 2);
  return I2cResult::kOk;
}

bool Hmc5883l::selfTest(I2cBus& bus, Clock& clock) {
  // Positive bias at gain 5, one single measurement (6 ms), then check every axis.
  self_test_passed_ = false;
  if (bus.writeByte(kAddress, kRegConfigA, kSelfTestConfigA) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegConfigB, kSelfTestConfigB) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegMode, kModeSingle) != I2cResult::kOk)
    return false;
  // Wait for data ready, at most 20 ms (the conversion takes 6 ms).
  uint8_t status = 0;
  for (int i = 0; i < 20 && (status & kStatusReady) == 0; ++i) {
    clock.waitUs(1000);
    if (bus.read(kAddress, kRegStatus, &status, 1) != I2cResult::kOk) return false;
  }
  int16_t v[3];
  if ((status & kStatusReady) == 0 || readXyz(bus, v) != I2cResult::kOk) return false;
  for (int i = 0; i < 3; ++i)
    if (v[i] < kSelfTestLow || v[i] > kSelfTestHigh) return false;
  return self_test_passed_ = true;
}

int Hmc5883l::poll(I2cBus& bus, int16_t out[3]) {
  // Data-ready first: reading the data registers clears it until the next measurement.
  uint8_t status = 0;
  if (bus.read(kAddress, kRegStatus, &status, 1) != I2cResult::kOk) {
    state_ = SensorState::kError;
    return -1;
  }
  if ((status & kStatusReady) == 0) return 0;
  if (readXyz(bus, out) != I2cResult::kOk) {
    state_ = SensorState::kError;
    return -1;
  }
  state_ = SensorState::kWorking;
  // An axis out of range reads -4096 (datasheet): the reading is unusable.
  if (out[0] == kOverflow || out[1] == kOverflow || out[2] == kOverflow) {
    ++overflows_;
    return -1;
  }
  return 1;
}

}  // namespace firmware
