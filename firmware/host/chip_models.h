// Register models of the board's four chips behind one I2cBus, for the drivers' host
// tests and for the sensor server that stands in for the I2C bus under QEMU. Each
// model keeps the chip's register map and its documented behaviour: IDs, reset
// values, the auto-incrementing register pointer, the data formats the
// configuration selects, data-ready and conversion times against the model's clock,
// and the positive-bias self-test. A chip can be made absent (no acknowledge) or
// given a wrong ID. Host only.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/bmp085.h"
#include "firmware/i2c_bus.h"

namespace firmware {
namespace model {

class ChipModel {
 public:
  virtual ~ChipModel() = default;
  virtual uint8_t address() const = 0;
  // Register access at model time now_us; false: the chip refuses (not acknowledged).
  virtual bool write(uint8_t reg, const uint8_t* data, size_t n, uint64_t now_us);
  virtual bool read(uint8_t reg, uint8_t* out, size_t n, uint64_t now_us);

  bool present = true;     // false: does not acknowledge its address
  uint32_t reads = 0, writes = 0;

 protected:
  virtual uint8_t readRegister(uint8_t reg, uint64_t now_us) { (void)now_us; return regs_[reg]; }
  virtual void writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) { (void)now_us; regs_[reg] = value; }
  // Where the register pointer goes after reg (auto-increment).
  virtual uint8_t nextRegister(uint8_t reg) const { return static_cast<uint8_t>(reg + 1); }
  std::array<uint8_t, 256> regs_{};
};

// ADXL345: acceleration in full-resolution counts (3.9 mg/LSB), output formatted as
// DATA_FORMAT says (full resolution or 10 bits, range clip), zero while not measuring.
class Adxl345Model : public ChipModel {
 public:
  Adxl345Model();
  uint8_t address() const override { return 0x53; }
  void setCounts(int32_t x, int32_t y, int32_t z) { counts_ = {x, y, z}; }
  std::array<int32_t, 3> counts_{0, 0, 256};

 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override;
};

// ITG-3200: rates in counts at FS_SEL = 3 (other FS_SEL values are not specified by
// the datasheet; the model then reads 0), the temperature register, big-endian.
class Itg3200Model : public ChipModel {
 public:
  Itg3200Model();
  uint8_t address() const override { return 0x68; }
  void setCounts(int32_t x, int32_t y, int32_t z) { counts_ = {x, y, z}; }
  // Die temperature, degC -> raw = (T - 35) * 280 - 13200.
  void setTemperatureDegc(double t);
  std::array<int32_t, 3> counts_{0, 0, 0};
  int16_t temperature_raw = 0;

 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override;
  void writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) override;
};

// HMC5883L: field in gauss; gain from CRB; continuous mode at CRA's rate, single mode
// (6 ms, then idle); data-ready set by a new measurement, cleared when the data
// registers are read; positive bias in CRA gives the self-test field; register
// pointer wraps after 12.
class Hmc5883lModel : public ChipModel {
 public:
  Hmc5883lModel();
  uint8_t address() const override { return 0x1E; }
  void setFieldGauss(double x, double y, double z) { field_ = {x, y, z}; }
  // Counts at gain 1 (1090 LSB/gauss), as the virtual board's sensor model gives them.
  void setCountsGain1(int32_t x, int32_t y, int32_t z) { setFieldGauss(x / 1090.0, y / 1090.0, z / 1090.0); }
  std::array<double, 3> field_{0.2, 0.0, -0.4};
  uint32_t measurements = 0;

 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override;
  void writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) override;
  uint8_t nextRegister(uint8_t reg) const override { return reg >= 12 ? 0 : static_cast<uint8_t>(reg + 1); }

 private:
  void update(uint64_t now_us);
  void measure();
  uint64_t next_us_ = 0;
  bool single_pending_ = false;
};

// BMP085: the datasheet's example calibration (AC1 = 408 ... MD = 2868) in its EEPROM;
// a conversion starts with a write to 0xF4 and its result appears in 0xF6..0xF8 after
// the datasheet's conversion time (SCO, bit 5 of 0xF4, set meanwhile). The raw UT and
// UP are either set directly or found from a true temperature and pressure by
// inverting the compensation.
class Bmp085Model : public ChipModel {
 public:
  Bmp085Model();
  uint8_t address() const override { return 0x77; }
  void setRaw(int32_t ut, int32_t up_oss0) { ut_ = ut; up_ = up_oss0 << 3; }
  // Raw values whose compensation gives t_decidegc and p_pa (nearest).
  void setTrue(int32_t t_decidegc, int32_t p_pa);
  static Bmp085Calibration exampleCalibration();
  uint32_t conversions = 0;

 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override;
  void writeRegister(uint8_t reg, uint8_t value, uint64_t now_us) override;

 private:
  void update(uint64_t now_us);
  int32_t ut_ = 27898;
  int32_t up_ = 23843 << 3;  // 19 bits: UP at oss 3 precision
  bool converting_ = false;
  uint8_t command_ = 0;
  uint64_t done_us_ = 0;
};

// Raw UT / UP (at oss) that the datasheet compensation maps to the wanted values,
// by bisection (both are monotonic in their raw value).
int32_t bmp085InvertTemperature(const Bmp085Calibration& cal, int32_t t_decidegc);
int32_t bmp085InvertPressure(const Bmp085Calibration& cal, int32_t ut, int32_t p_pa, int oss);

// The bus: dispatches by address at the model clock; counts transfers.
class ModelBus : public I2cBus {
 public:
  ModelBus(Adxl345Model& a, Itg3200Model& g, Hmc5883lModel& m, Bmp085Model& b) : chips_{&a, &g, &m, &b} {}
  I2cResult write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) override;
  I2cResult read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) override;
  uint64_t now_us = 0;
  uint64_t transfers = 0;

 private:
  ChipModel* find(uint8_t addr);
  std::array<ChipModel*, 4> chips_;
};

}  // namespace model
}  // namespace firmware
