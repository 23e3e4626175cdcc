// One I2C interface for the sensor drivers: register writes and reads on a 7-bit
// address. PORTABLE (no heap, no exceptions): the STM32F4 I2C1 backend, the emulation
// backend (register transactions over USART2 to the sensor server) and the host
// tests' register models all implement it, and the drivers never know which one.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace firmware {

enum class I2cResult : uint8_t {
  kOk = 0,
  kNack,       // no device acknowledged the address (absent chip)
  kTimeout,    // the transfer did not finish in time (stuck bus, silent link)
  kBusError,   // arbitration lost, bus error, refused transaction
  kBadLength,  // n outside 1..kMaxTransfer
};

constexpr size_t kMaxI2cTransfer = 32;

class I2cBus {
 public:
  // Writes data[0..n) into consecutive registers starting at reg.
  // (Default bodies instead of pure virtuals: a pure virtual pulls in the C++ runtime's
  // __cxa_pure_virtual, which the image must not link.)
  virtual I2cResult write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) {
    (void)addr, (void)reg, (void)data, (void)n;
    return I2cResult::kBusError;
  }
  // Reads n bytes from consecutive registers starting at reg (the chip's auto-increment).
  virtual I2cResult read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) {
    (void)addr, (void)reg, (void)out, (void)n;
    return I2cResult::kBusError;
  }
  // Frees a stuck bus (SCL pulses until SDA is released, STOP, peripheral re-init);
  // true when the bus is idle afterwards. Backends without a physical bus return true.
  virtual bool recover() { return true; }
  // Bus recoveries done so far (reported in the status and in L frames).
  virtual uint32_t recoveries() const { return 0; }

  I2cResult writeByte(uint8_t addr, uint8_t reg, uint8_t value) { return write(addr, reg, &value, 1); }

 protected:
  ~I2cBus() = default;  // not deleted through the interface: no deleting destructor (no heap)
};

}  // namespace firmware

