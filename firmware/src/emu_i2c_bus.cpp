#include "firmware/emu_i2c_bus.h"

namespace firmware {

I2cResult EmuI2cBus::write(uint8_t addr, uint8_t reg, const uint8_t* data, size_t n) {
  return transact(emu::kOpWrite, addr, reg, data, nullptr, n);
}

I2cResult EmuI2cBus::read(uint8_t addr, uint8_t reg, uint8_t* out, size_t n) {
  return transact(emu::kOpRead, addr, reg, nullptr, out, n);
}

I2cResult EmuI2cBus::transact(uint8_t op, uint8_t addr, uint8_t reg, const uint8_t* data, uint8_t* out,
                              size_t n) {
  if (n == 0 || n > kMaxI2cTransfer) return I2cResult::kBadLength;
  // Send the request under a fresh sequence number.
  emu::Request req;
  req.op = op;
  req.seq = ++seq_;
  req.addr = addr;
  req.reg = reg;
  req.n = static_cast<uint8_t>(n);
  if (op == emu::kOpWrite)
    for (size_t i = 0; i < n; ++i) req.data[i] = data[i];
  uint8_t frame[emu::kMaxFrame];
  const size_t len = emu::encodeRequest(req, frame, sizeof frame);
  parser_.reset();
  const uint32_t c0 = clock_.cycles();
  link_.send(frame, len);
  ++counters_.transactions;
  // A read: START, address, register, repeated START, address, n bytes, STOP;
  // a write: START, address, register, n bytes, STOP (9 bits per byte with its ACK).
  bus_bits_ += static_cast<uint32_t>(op == emu::kOpRead ? 9 * (3 + n) + 3 : 9 * (2 + n) + 2);

  // Wait for its response; responses to earlier requests are skipped.
  const uint32_t start = clock_.micros();
  while (true) {
    const int byte = link_.receive();
    if (byte >= 0) {
      if (!parser_.feed(static_cast<uint8_t>(byte))) continue;
      const emu::Response& r = parser_.frame();
      if (r.seq != req.seq) {
        ++counters_.stale;
        continue;
      }
      waited_cycles_ += clock_.cycles() - c0;
      if (r.status != I2cResult::kOk) {
        if (r.status == I2cResult::kBusError || r.status == I2cResult::kBadLength) ++counters_.refused;
        return r.status;
      }
      // A read must bring exactly the bytes asked for.
      if (op == emu::kOpRead) {
        if (r.n != n) {
          ++counters_.refused;
          return I2cResult::kBusError;
        }
        for (size_t i = 0; i < n; ++i) out[i] = r.data[i];
      }
      return I2cResult::kOk;
    }
    if (clock_.micros() - start >= timeout_us_) {
      waited_cycles_ += clock_.cycles() - c0;
      ++counters_.timeouts;
      return I2cResult::kTimeout;
    }
  }
}

}  // namespace firmware
