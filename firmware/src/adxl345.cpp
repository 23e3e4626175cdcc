#include "firmware/adxl345.h"

namespace firmware {

SensorState Adxl345::init(I2cBus& bus, const Adxl345Config& c) {
  // Identify the chip.
  uint8_t id = 0;
  const I2cResult r = bus.read(kAddress, kRegDevId, &id, 1);
  if (r != I2cResult::kOk) return state_ = probeFailure(r);
  if (id != kDeviceId) return state_ = SensorState::kError;
  state_ = SensorState::kConnected;

  // Rate, full resolution +-16 g, FIFO mode, then measurement on.
  const uint8_t fifo = c.fifo_stream ? kFifoStream : kFifoBypass;
  if (bus.writeByte(kAddress, kRegBwRate, c.rate_code) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegDataFormat, kFormatFullRes16g) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegFifoCtl, fifo) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegPowerCtl, kPowerMeasure) != I2cResult::kOk)
    return state_ = SensorState::kError;

  // The configuration must read back as written.
  uint8_t rate = 0, format = 0, power = 0;
  if (bus.read(kAddress, kRegBwRate, &rate, 1) != I2cResult::kOk ||
      bus.read(kAddress, kRegDataFormat, &format, 1) != I2cResult::kOk ||
      bus.read(kAddress, kRegPowerCtl, &power, 1) != I2cResult::kOk)
    return state_ = SensorState::kError;
  if ((rate & 0x1F) != c.rate_code || (format & 0x0F) != kFormatFullRes16g || (power & kPowerMeasure) == 0)
    return state_ = SensorState::kError;
  return state_ = SensorState::kConfigured;
}

bool Adxl345::read(I2cBus& bus, int16_t out[3]) {
  // DATAX0..DATAZ1 in one burst (the datasheet's way to keep the axes of one sample).
  uint8_t raw[6];
  if (bus.read(kAddress, kRegDataX0, raw, sizeof raw) != I2cResult::kOk) {
    state_ = SensorState::kError;
    return false;
  }
  for (int i = 0; i < 3; ++i) out[i] = le16(raw + 2 * i);
  state_ = SensorState::kWorking;
  return true;
}

}  // namespace firmware
