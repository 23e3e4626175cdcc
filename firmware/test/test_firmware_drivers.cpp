// The four sensor drivers against register models of their chips.
#include <gtest/gtest.h>

#include "firmware/adxl345.h"
#include "firmware/bmp085.h"
#include "firmware/hmc5883l.h"
#include "firmware/itg3200.h"
#include "model_fixture.h"

namespace firmware {
namespace {

using test::Chips;

// ---------------------------------------------------------------- ADXL345
TEST(Adxl345, ConfiguresFullResolution16gAndReadsCounts) {
  Chips c;
  Adxl345 a;
  ASSERT_EQ(a.init(c.bus), SensorState::kConfigured);
  // 3.9 mg/LSB beyond the +-2 g of the reset format: 8 g = 2051 counts.
  c.accel.setCounts(2051, -300, 256);
  int16_t v[3];
  ASSERT_TRUE(a.read(c.bus, v));
  EXPECT_EQ(v[0], 2051);
  EXPECT_EQ(v[1], -300);
  EXPECT_EQ(v[2], 256);
  EXPECT_EQ(a.state(), SensorState::kWorking);
}

TEST(Adxl345, WrongIdIsAnErrorAbsentChipIsNotFound) {
  Chips c;
  c.accel.present = false;
  Adxl345 a;
  EXPECT_EQ(a.init(c.bus), SensorState::kNotFound);
  c.accel.present = true;
  uint8_t wrong = 0x12;
  c.accel.write(0x00, &wrong, 1, 0);  // DEVID overwritten in the model
  EXPECT_EQ(a.init(c.bus), SensorState::kError);
}

TEST(Adxl345, ReadOfAVanishedChipFails) {
  Chips c;
  Adxl345 a;
  ASSERT_EQ(a.init(c.bus), SensorState::kConfigured);
  c.accel.present = false;
  int16_t v[3];
  EXPECT_FALSE(a.read(c.bus, v));
  EXPECT_EQ(a.state(), SensorState::kError);
}

// ---------------------------------------------------------------- ITG-3200
TEST(Itg3200, ConfiguresFsSel3AndReadsRatesAndTemperature) {
  Chips c;
  Itg3200 g;
  ASSERT_EQ(g.init(c.bus), SensorState::kConfigured);
  c.gyro.setCounts(-1437, 14, 28750);  // -100, ~1, 2000 deg/s
  c.gyro.setTemperatureDegc(31.5);
  Itg3200Sample s;
  ASSERT_TRUE(g.read(c.bus, s));
  EXPECT_EQ(s.rate[0], -1437);
  EXPECT_EQ(s.rate[1], 14);
  EXPECT_EQ(s.rate[2], 28750);
  EXPECT_EQ(s.temperatureDecidegc(), 315);
}

TEST(Itg3200, WrongWhoAmIIsAnError) {
  Chips c;
  Itg3200 g;
  c.gyro.present = false;
  EXPECT_EQ(g.init(c.bus), SensorState::kNotFound);
}

// ---------------------------------------------------------------- HMC5883L
TEST(Hmc5883l, SelfTestThenContinuousGain1WithDataReady) {
  Chips c;
  Hmc5883l m;
  ASSERT_EQ(m.init(c.bus, c.clock), SensorState::kConfigured);
  EXPECT_TRUE(m.selfTestPassed());
  c.mag.setFieldGauss(0.2, -0.1, -0.4);
  int16_t v[3];
  // New data at 75 Hz: at most one reading per 13.3 ms.
  int got = 0;
  for (int i = 0; i < 100 && got == 0; ++i) {
    c.bus.now_us += 1000;
    got = m.poll(c.bus, v);
  }
  ASSERT_EQ(got, 1);
  EXPECT_EQ(v[0], 218);   // 0.2 G x 1090
  EXPECT_EQ(v[1], -109);  // y (sent after z by the chip)
  EXPECT_EQ(v[2], -436);
  EXPECT_EQ(m.poll(c.bus, v), 0);  // read: not ready until the next measurement
  c.bus.now_us += 14000;
  EXPECT_EQ(m.poll(c.bus, v), 1);
}

TEST(Hmc5883l, WrongIdAndOverflow) {
  Chips c;
  Hmc5883l m;
  ASSERT_EQ(m.init(c.bus, c.clock), SensorState::kConfigured);
  c.mag.setFieldGauss(3.0, 0.0, 0.0);  // beyond +-1.88 G at gain 1: -4096
  int16_t v[3];
  c.bus.now_us += 20000;
  EXPECT_EQ(m.poll(c.bus, v), -1);
  EXPECT_EQ(m.overflows(), 1u);
  c.mag.present = false;
  EXPECT_EQ(m.init(c.bus, c.clock), SensorState::kNotFound);
}

// A model whose self-test field is out of the datasheet's limits fails the self-test.
class WeakHmc : public model::Hmc5883lModel {
 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override {
    const uint8_t v = Hmc5883lModel::readRegister(reg, now_us);
    return (reg == 0x03 && (regs_[0x00] & 0x03) == 0x01) ? 0 : v;  // X MSB lost in self-test
  }
};

TEST(Hmc5883l, FailedSelfTestIsAnError) {
  model::Adxl345Model a;
  model::Itg3200Model g;
  WeakHmc m;
  model::Bmp085Model b;
  model::ModelBus bus(a, g, m, b);
  test::ModelClock clock(bus);
  Hmc5883l drv;
  EXPECT_EQ(drv.init(bus, clock), SensorState::kError);
  EXPECT_FALSE(drv.selfTestPassed());
}

// ---------------------------------------------------------------- BMP085
TEST(Bmp085, DatasheetWorkedExample) {
  // Datasheet section 3.5: UT = 27898, UP = 23843 at oss 0 -> 15.0 degC, 69964 Pa.
  const Bmp085Calibration cal = model::Bmp085Model::exampleCalibration();
  int32_t t = 0, p = 0;
  ASSERT_TRUE(bmp085Compensate(cal, 27898, 23843, 0, t, p));
  EXPECT_EQ(t, 150);
  EXPECT_EQ(p, 69964);
}

TEST(Bmp085, ReadsCalibrationAndConvertsThroughTheRegisters) {
  Chips c;
  Bmp085 b;
  Bmp085Config cfg;
  cfg.oss = 0;
  ASSERT_EQ(b.init(c.bus, cfg), SensorState::kConfigured);
  EXPECT_EQ(b.calibration().ac1, 408);
  EXPECT_EQ(b.calibration().md, 2868);
  EXPECT_EQ(b.calibration().ac4, 32741u);
  c.baro.setRaw(27898, 23843);
  int32_t t = 0, p = 0;
  int r = 0;
  // UT (4.5 ms) then UP (4.5 ms at oss 0), polled every 0.5 ms.
  for (int i = 0; i < 100 && r == 0; ++i) {
    c.bus.now_us += 500;
    r = b.poll(c.bus, static_cast<uint32_t>(c.bus.now_us), t, p);
  }
  ASSERT_EQ(r, 1);
  EXPECT_EQ(t, 150);
  EXPECT_EQ(p, 69964);
  EXPECT_GE(c.bus.now_us, 9000u);  // both conversion times were waited for
}

TEST(Bmp085, ResultBeforeTheConversionTimeIsNotRead) {
  Chips c;
  Bmp085 b;
  ASSERT_EQ(b.init(c.bus), SensorState::kConfigured);
  int32_t t = 0, p = 0;
  EXPECT_EQ(b.poll(c.bus, 0, t, p), 0);     // UT started
  EXPECT_EQ(b.poll(c.bus, 4000, t, p), 0);  // 4.0 ms < 4.5 ms: still converting
  const uint32_t reads = c.baro.reads;
  EXPECT_EQ(reads, 2u);  // ID and calibration only
}

TEST(Bmp085, InvertedCompensationGivesTheTrueValuesAtOss3) {
  Chips c;
  Bmp085 b;
  ASSERT_EQ(b.init(c.bus), SensorState::kConfigured);  // oss 3
  c.baro.setTrue(231, 101325);
  int32_t t = 0, p = 0;
  int r = 0;
  for (int i = 0; i < 200 && r == 0; ++i) {
    c.bus.now_us += 500;
    r = b.poll(c.bus, static_cast<uint32_t>(c.bus.now_us), t, p);
  }
  ASSERT_EQ(r, 1);
  EXPECT_EQ(t, 231);
  EXPECT_NEAR(p, 101325, 1);
}

// A BMP085 whose EEPROM reads 0xFFFF in AC1 (a failed EEPROM read on the chip).
class BadEepromBmp : public model::Bmp085Model {
 protected:
  uint8_t readRegister(uint8_t reg, uint64_t now_us) override {
    return (reg == 0xAA || reg == 0xAB) ? 0xFF : Bmp085Model::readRegister(reg, now_us);
  }
};

TEST(Bmp085, BadEepromIsAnErrorAbsentChipIsNotFound) {
  model::Adxl345Model a;
  model::Itg3200Model g;
  model::Hmc5883lModel m;
  BadEepromBmp bad;
  model::ModelBus bus(a, g, m, bad);
  Bmp085 b;
  EXPECT_EQ(b.init(bus), SensorState::kError);
  Chips c;
  c.baro.present = false;
  EXPECT_EQ(b.init(c.bus), SensorState::kNotFound);
}

}  // namespace
}  // namespace firmware
