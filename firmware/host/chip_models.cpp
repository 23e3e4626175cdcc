#include "chip_models.h"

#include <algorithm>
#include <cmath>

namespace firmware {
namespace model {
namespace {

int16_t clip16(double v, double lim) { return static_cast<int16_t>(std::lround(std::max(-lim, std::min(lim, v)))); }

}  // namespace

bool ChipModel::write(uint8_t reg, const uint8_t* data, size_t n, uint64_t now_us) {
  if (!present) return false;
  ++writes;
  for (size_t i = 0; i < n; ++i) {
    writeRegister(reg, data[i], now_us);
    reg = nextRegister(reg);
  }
  return true;
}

bool ChipModel::read(uint8_t reg, uint8_t* out, size_t n, uint64_t now_us) {
  if (!present) return false;
  ++reads;
  for (size_t i = 0; i < n; ++i) {
    out[i] = readRegister(reg, now_us);
    reg = nextRegister(reg);
  }
  return true;
}

// ---------------------------------------------------------------- ADXL345
Adxl345Model::Adxl345Model() {
  regs_[0x00] = 0xE5;  // DEVID
  regs_[0x2C] = 0x0A;  // BW_RATE reset: 100 Hz
}

uint8_t Adxl345Model::readRegister(uint8_t reg, uint64_t now_us) {
  (void)now_us;
  if (reg < 0x32 || reg > 0x37) return regs_[reg];
  if ((regs_[0x2D] & 0x08) == 0) return 0;  // standby: no measurement
  // Counts in the selected format: full resolution keeps 3.9 mg/LSB up to the range,
  // 10-bit mode scales to range / 512.
  const uint8_t format = regs_[0x31];
  const double range_g = 2.0 * (1 << (format & 0x03));
  const double g = counts_[(reg - 0x32) / 2] * 0.0039;
  const int16_t v = (format & 0x08) ? clip16(g / 0.0039, range_g / 0.0039) : clip16(g / (range_g / 512.0), 511);
  const uint16_t u = static_cast<uint16_t>(v);
  return ((reg - 0x32) % 2 == 0) ? static_cast<uint8_t>(u & 0xFF) : static_cast<uint8_t>(u >> 8);
}

// ---------------------------------------------------------------- ITG-3200
Itg3200Model::Itg3200Model() {
  regs_[0x00] = 0x68;  // WHO_AM_I
  setTemperatureDegc(25.0);
}

void Itg3200Model::setTemperatureDegc(double t) {
  temperature_raw = static_cast<int16_t>(std::lround((t - 35.0) * 280.0 - 13200.0));
}

void Itg3200Model::writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) {
  (void)now_us;
  if (reg == 0x00) return;  // WHO_AM_I is fixed here (writable on the chip, not used)
  regs_[reg] = value;
}

uint8_t Itg3200Model::readRegister(uint8_t reg, uint64_t now_us) {
  (void)now_us;
  if (reg < 0x1B || reg > 0x22) return regs_[reg];
  int16_t v;
  if (reg <= 0x1C) {
    v = temperature_raw;
  } else {
    const bool fs_ok = ((regs_[0x16] >> 3) & 0x03) == 3;
    v = fs_ok ? clip16(counts_[(reg - 0x1D) / 2], 32767) : 0;
  }
  const uint16_t u = static_cast<uint16_t>(v);
  return ((reg - 0x1B) % 2 == 0) ? static_cast<uint8_t>(u >> 8) : static_cast<uint8_t>(u & 0xFF);
}

// ---------------------------------------------------------------- HMC5883L
Hmc5883lModel::Hmc5883lModel() {
  regs_[0x00] = 0x10;  // CRA reset: 15 Hz
  regs_[0x01] = 0x20;  // CRB reset: gain 1
  regs_[0x02] = 0x01;  // single-measurement mode
  regs_[0x0A] = 'H';
  regs_[0x0B] = '4';
  regs_[0x0C] = '3';
}

void Hmc5883lModel::measure() {
  // Gain (LSB/gauss) of CRB's GN bits; the positive bias replaces the field.
  static const double kGain[8] = {1370, 1090, 820, 660, 440, 390, 330, 230};
  const double gain = kGain[regs_[0x01] >> 5];
  const bool bias = (regs_[0x00] & 0x03) == 0x01;
  const double f[3] = {bias ? 1.16 : field_[0], bias ? 1.16 : field_[1], bias ? 1.08 : field_[2]};
  int16_t c[3];
  for (int i = 0; i < 3; ++i) {
    const double v = f[i] * gain;
    c[i] = (v < -2048 || v > 2047) ? int16_t{-4096} : static_cast<int16_t>(std::lround(v));
  }
  // Data registers in X, Z, Y order, MSB first; data ready.
  const int16_t order[3] = {c[0], c[2], c[1]};
  for (int i = 0; i < 3; ++i) {
    regs_[0x03 + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(order[i]) >> 8);
    regs_[0x04 + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(order[i]) & 0xFF);
  }
  regs_[0x09] |= 0x01;
  ++measurements;
}

void Hmc5883lModel::update(uint64_t now_us) {
  const uint8_t mode = regs_[0x02] & 0x03;
  if (mode == 0x00) {
    // Continuous: one measurement per output period of CRA's DO bits.
    static const double kRateHz[8] = {0.75, 1.5, 3, 7.5, 15, 30, 75, 75};
    const uint64_t period = static_cast<uint64_t>(1e6 / kRateHz[(regs_[0x00] >> 2) & 0x07]);
    if (now_us >= next_us_) {
      measure();
      next_us_ += period;  // on the chip's own schedule, not on the reader's
      if (next_us_ <= now_us) next_us_ = now_us + period;
    }
  } else if (mode == 0x01 && single_pending_ && now_us >= next_us_) {
    // Single: one measurement 6 ms after the request, then idle.
    measure();
    single_pending_ = false;
    regs_[0x02] = static_cast<uint8_t>((regs_[0x02] & ~0x03) | 0x03);
  }
}

void Hmc5883lModel::writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) {
  if (reg > 0x02) return;  // only the configuration and mode registers are writable
  regs_[reg] = value;
  if (reg == 0x02) {
    next_us_ = now_us + 6000;
    single_pending_ = (value & 0x03) == 0x01;
    regs_[0x09] &= static_cast<uint8_t>(~0x01);
  }
}

uint8_t Hmc5883lModel::readRegister(uint8_t reg, uint64_t now_us) {
  update(now_us);
  const uint8_t v = regs_[reg];
  if (reg == 0x08) regs_[0x09] &= static_cast<uint8_t>(~0x01);  // all data read: not ready
  return v;
}

// ---------------------------------------------------------------- BMP085
Bmp085Calibration Bmp085Model::exampleCalibration() {
  return Bmp085Calibration{408, -72, -14383, 32741, 32757, 23153, 6190, 4, -32768, -8711, 2868};
}

Bmp085Model::Bmp085Model() {
  regs_[0xD0] = 0x55;
  const Bmp085Calibration c = exampleCalibration();
  const int32_t w[11] = {c.ac1, c.ac2, c.ac3, c.ac4, c.ac5, c.ac6, c.b1, c.b2, c.mb, c.mc, c.md};
  for (int i = 0; i < 11; ++i) {
    regs_[0xAA + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(w[i]) >> 8);
    regs_[0xAB + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(w[i]) & 0xFF);
  }
}

void Bmp085Model::setTrue(int32_t t_decidegc, int32_t p_pa) {
  const Bmp085Calibration c = exampleCalibration();
  ut_ = bmp085InvertTemperature(c, t_decidegc);
  up_ = bmp085InvertPressure(c, ut_, p_pa, 3);
}

void Bmp085Model::update(uint64_t now_us) {
  if (!converting_ || now_us < done_us_) return;
  // Conversion done: UT in 0xF6/0xF7, or UP << (8 - oss) in 0xF6..0xF8.
  converting_ = false;
  if (command_ == 0x2E) {
    regs_[0xF6] = static_cast<uint8_t>(ut_ >> 8);
    regs_[0xF7] = static_cast<uint8_t>(ut_ & 0xFF);
  } else {
    const int oss = command_ >> 6;
    const int32_t up = (up_ >> (3 - oss)) << (8 - oss);
    regs_[0xF6] = static_cast<uint8_t>(up >> 16);
    regs_[0xF7] = static_cast<uint8_t>((up >> 8) & 0xFF);
    regs_[0xF8] = static_cast<uint8_t>(up & 0xFF);
  }
  ++conversions;
}

void Bmp085Model::writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) {
  if (reg != 0xF4) return;
  // Known commands start a conversion; anything else is ignored.
  const bool temperature = value == 0x2E;
  const bool pressure = (value & 0x3F) == 0x34;
  if (!temperature && !pressure) return;
  command_ = value;
  converting_ = true;
  done_us_ = now_us + (temperature ? kBmp085TemperatureTimeUs : bmp085PressureTimeUs(value >> 6));
}

uint8_t Bmp085Model::readRegister(uint8_t reg, uint64_t now_us) {
  update(now_us);
  if (reg == 0xF4) return static_cast<uint8_t>(command_ | (converting_ ? 0x20 : 0x00));
  return regs_[reg];
}

int32_t bmp085InvertTemperature(const Bmp085Calibration& cal, int32_t t_decidegc) {
  int32_t lo = 0, hi = 65535;
  // T grows with UT: the smallest UT reaching the wanted T.
  while (lo < hi) {
    const int32_t mid = (lo + hi) / 2;
    int32_t t = 0, p = 0;
    bmp085Compensate(cal, mid, 0, 0, t, p);
    if (t < t_decidegc) lo = mid + 1; else hi = mid;
  }
  return lo;
}

int32_t bmp085InvertPressure(const Bmp085Calibration& cal, int32_t ut, int32_t p_pa, int oss) {
  int32_t lo = 0, hi = (1 << (16 + oss)) - 1;
  // p grows with UP: the smallest UP reaching the wanted pressure.
  while (lo < hi) {
    const int32_t mid = (lo + hi) / 2;
    int32_t t = 0, p = 0;
    bmp085Compensate(cal, ut, mid, oss, t, p);
    if (p < p_pa) lo = mid + 1; else hi = mid;
  }
  return lo;
}

// ---------------------------------------------------------------- bus
ChipModel* ModelBus::find(uint8_t addr) {
  for (ChipModel* c : chips_)
    if (c->address() == addr) return c;
  return nullptr;
}

I2cResult ModelBus::write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) {
  if (n == 0 || n > kMaxI2cTransfer) return I2cResult::kBadLength;
  ++transfers;
  ChipModel* c = find(addr);
  return (c && c->write(reg, data, n, now_us)) ? I2cResult::kOk : I2cResult::kNack;
}

I2cResult ModelBus::read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) {
  if (n == 0 || n > kMaxI2cTransfer) return I2cResult::kBadLength;
  ++transfers;
  ChipModel* c = find(addr);
  return (c && c->read(reg, out, n, now_us)) ? I2cResult::kOk : I2cResult::kNack;
}

}  // namespace model
}  // namespace firmware
