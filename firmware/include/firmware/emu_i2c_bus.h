// The emulation backend of I2cBus: each register transaction goes as one request to
// the sensor server over a byte link (USART2 under QEMU) and waits, bounded by
// timeout_us, for the response with the same sequence number. PORTABLE: the link and
// the clock are interfaces (USART2 + TIM2 in the image, fakes in the host tests).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "firmware/clock.h"
#include "firmware/emu_link.h"
#include "firmware/i2c_bus.h"

namespace firmware {

class ByteLink {
 public:
  virtual void send(const uint8_t* data, size_t n) { (void)data, (void)n; }
  // The next received byte, or -1 when none is waiting.
  virtual int receive() { return -1; }

 protected:
  ~ByteLink() = default;
};

struct EmuLinkCounters {
  uint32_t transactions = 0;
  uint32_t timeouts = 0;
  uint32_t refused = 0;   // the server answered kBusError / kBadLength
  uint32_t stale = 0;     // responses to an earlier, timed-out request
};

class EmuI2cBus : public I2cBus {
 public:
  EmuI2cBus(ByteLink& link, Clock& clock, uint32_t timeout_us = 3000)
      : link_(link), clock_(clock), timeout_us_(timeout_us) {}

  I2cResult write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) override;
  I2cResult read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) override;

  const EmuLinkCounters& counters() const { return counters_; }
  const emu::ParserCounters& parserCounters() const { return parser_.counters(); }
  // Cycles (Clock::cycles) spent waiting for responses: the loop's cost leaves the
  // emulated link out, it is no part of the real board's work.
  uint32_t waitedCycles() const { return waited_cycles_; }
  // Bits the same transfers would take on a real I2C bus (address, register, data
  // bytes with their acknowledge bits, START/repeated START/STOP): the bus time at
  // 400 kHz that a polled I2C backend would add to the loop.
  uint32_t busBits() const { return bus_bits_; }

 private:
  I2cResult transact(uint8_t op, uint8_t addr, uint8_t reg, const uint8_t* data, uint8_t* out, size_t n);

  ByteLink& link_;
  Clock& clock_;
  uint32_t timeout_us_;
  uint8_t seq_ = 0;
  emu::ResponseParser parser_;
  EmuLinkCounters counters_;
  uint32_t waited_cycles_ = 0;
  uint32_t bus_bits_ = 0;
};

}  // namespace firmware
