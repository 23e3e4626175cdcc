// The real board's I2C backend: the STM32F4's I2C1 master on PB6 (SCL) / PB7 (SDA),
// 400 kHz fast mode, polled with a time limit on every event. A transfer that times
// out or finds the bus busy recovers it (nine SCL pulses by hand until the slave
// lets SDA go, a STOP, a peripheral reset) and reports kTimeout: the loop never hangs.
#pragma once

#include "firmware/clock.h"
#include "firmware/i2c_bus.h"

namespace stm32 {

class I2c1Bus : public firmware::I2cBus {
 public:
  explicit I2c1Bus(firmware::Clock& clock, uint32_t timeout_us = 2000) : clock_(clock), timeout_us_(timeout_us) {}
  void init();

  firmware::I2cResult write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) override;
  firmware::I2cResult read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) override;
  bool recover() override;
  uint32_t recoveries() const override { return recoveries_; }

 private:
  firmware::I2cResult start(uint8_t addr_rw, uint32_t t0);
  bool waitSr1(uint32_t mask, uint32_t t0);
  firmware::I2cResult fail(firmware::I2cResult r);

  firmware::Clock& clock_;
  uint32_t timeout_us_;
  uint32_t recoveries_ = 0;
};

}  // namespace stm32
