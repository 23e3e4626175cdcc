#include "firmware/itg3200.h"

namespace firmware {

SensorState Itg3200::init(I2cBus& bus, const Itg3200Config& c) {
  // WHO_AM_I holds the address's bits 6:1 (bit 0 is the AD0 pin, not stored).
  uint8_t who = 0;
  const I2cResult r = bus.read(kAddress, kRegWhoAmI, &who, 1);
  if (r != I2cResult::kOk) return state_ = probeFailure(r);
  if ((who & 0x7E) != (kAddress & 0x7E)) return state_ = SensorState::kError;
  state_ = SensorState::kConnected;

  // Clock from the PLL, then rate divider and range + low-pass filter.
  const uint8_t dlpf_fs = static_cast<uint8_t>(kFsSel2000 | (c.dlpf_cfg & 0x07));
  if (bus.writeByte(kAddress, kRegPwrMgm, kClkPllX) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegSmplrtDiv, c.smplrt_div) != I2cResult::kOk ||
      bus.writeByte(kAddress, kRegDlpfFs, dlpf_fs) != I2cResult::kOk)
    return state_ = SensorState::kError;

  // Read back: a wrong FS_SEL would scale every reading wrongly.
  uint8_t back[2] = {0, 0};
  if (bus.read(kAddress, kRegSmplrtDiv, back, 2) != I2cResult::kOk) return state_ = SensorState::kError;
  if (back[0] != c.smplrt_div || back[1] != dlpf_fs) return state_ = SensorState::kError;
  return state_ = SensorState::kConfigured;
}

bool Itg3200::read(I2cBus& bus, Itg3200Sample& out) {
  // TEMP_OUT_H .. GYRO_ZOUT_L, big-endian, in one burst.
  uint8_t raw[8];
  if (bus.read(kAddress, kRegTempOutH, raw, sizeof raw) != I2cResult::kOk) {
    state_ = SensorState::kError;
    return false;
  }
  out.temperature_raw = be16(raw);
  for (int i = 0; i < 3; ++i) out.rate[i] = be16(raw + 2 + 2 * i);
  state_ = SensorState::kWorking;
  return true;
}

}  // namespace firmware
