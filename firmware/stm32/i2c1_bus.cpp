#include "i2c1_bus.h"

#include "registers.h"

namespace stm32 {
namespace {

using firmware::I2cResult;

constexpr uint32_t kCr1Pe = 1u << 0, kCr1Start = 1u << 8, kCr1Stop = 1u << 9, kCr1Ack = 1u << 10,
                   kCr1Swrst = 1u << 15;
constexpr uint32_t kSr1Sb = 1u << 0, kSr1Addr = 1u << 1, kSr1Btf = 1u << 2, kSr1Rxne = 1u << 6,
                   kSr1Txe = 1u << 7, kSr1Berr = 1u << 8, kSr1Arlo = 1u << 9, kSr1Af = 1u << 10;
constexpr uint32_t kSr2Busy = 1u << 1;
constexpr int kScl = 6, kSda = 7;
constexpr int kPins[2] = {kScl, kSda};

uint32_t i2c(uint32_t offset) { return kI2c1 + offset; }

void pinsAsI2c() {
  // PB6/PB7: alternate function 4, open drain, pull-ups.
  for (const int n : kPins) {
    reg(kGpioB + kModer) = (reg(kGpioB + kModer) & ~(3u << (2 * n))) | (2u << (2 * n));
    reg(kGpioB + kOtyper) |= 1u << n;
    reg(kGpioB + kOspeedr) |= 3u << (2 * n);
    reg(kGpioB + kPupdr) = (reg(kGpioB + kPupdr) & ~(3u << (2 * n))) | (1u << (2 * n));
    reg(kGpioB + kAfrl) = (reg(kGpioB + kAfrl) & ~(0xFu << (4 * n))) | (4u << (4 * n));
  }
}

void pinsAsGpio() {
  // PB6/PB7: open-drain outputs driven by hand, released (high).
  reg(kGpioB + kBsrr) = (1u << kScl) | (1u << kSda);
  for (const int n : kPins) reg(kGpioB + kModer) = (reg(kGpioB + kModer) & ~(3u << (2 * n))) | (1u << (2 * n));
}

void setPin(int n, bool high) { reg(kGpioB + kBsrr) = high ? (1u << n) : (1u << (n + 16)); }
bool sdaHigh() { return (reg(kGpioB + kIdr) & (1u << kSda)) != 0; }

}  // namespace

void I2c1Bus::init() {
  // Clocks, pins, a reset of the peripheral, then 400 kHz fast mode (duty 2:1).
  reg(kRccAhb1Enr) |= 1u << 1;
  reg(kRccApb1Enr) |= 1u << 21;
  pinsAsI2c();
  reg(i2c(kI2cCr1)) = kCr1Swrst;
  reg(i2c(kI2cCr1)) = 0;
  reg(i2c(kI2cCr2)) = kApb1Hz / 1000000;                      // FREQ in MHz
  reg(i2c(kI2cCcr)) = (1u << 15) | (kApb1Hz / (3 * 400000));  // F/S, CCR = 35
  reg(i2c(kI2cTrise)) = kApb1Hz / 1000000 * 300 / 1000 + 1;   // 300 ns rise time
  reg(i2c(kI2cCr1)) = kCr1Pe;
}

bool I2c1Bus::recover() {
  // Nine clock pulses with SDA released let a slave stuck mid-byte finish it; then a
  // STOP by hand (SDA rising while SCL is high) and a fresh peripheral.
  ++recoveries_;
  reg(i2c(kI2cCr1)) = 0;
  pinsAsGpio();
  for (int i = 0; i < 9 && !sdaHigh(); ++i) {
    setPin(kScl, false);
    clock_.waitUs(5);
    setPin(kScl, true);
    clock_.waitUs(5);
  }
  setPin(kSda, false);
  clock_.waitUs(5);
  setPin(kScl, true);
  clock_.waitUs(5);
  setPin(kSda, true);
  clock_.waitUs(5);
  init();
  return (reg(i2c(kI2cSr2)) & kSr2Busy) == 0;
}

I2cResult I2c1Bus::fail(I2cResult r) {
  // STOP, clear the flags; a bus still busy (a slave holding SDA) is recovered.
  reg(i2c(kI2cCr1)) |= kCr1Stop;
  reg(i2c(kI2cSr1)) = 0;
  if (r == I2cResult::kTimeout || (reg(i2c(kI2cSr2)) & kSr2Busy)) recover();
  return r;
}

bool I2c1Bus::waitSr1(uint32_t mask, uint32_t t0) {
  while ((reg(i2c(kI2cSr1)) & mask) == 0) {
    if (reg(i2c(kI2cSr1)) & (kSr1Af | kSr1Berr | kSr1Arlo)) return false;
    if (clock_.micros() - t0 > timeout_us_) return false;
  }
  return true;
}

I2cResult I2c1Bus::start(uint8_t addr_rw, uint32_t t0) {
  // START, then the address byte; a missing acknowledge is kNack.
  reg(i2c(kI2cCr1)) |= kCr1Start;
  if (!waitSr1(kSr1Sb, t0)) return I2cResult::kTimeout;
  reg(i2c(kI2cDr)) = addr_rw;
  if (!waitSr1(kSr1Addr, t0)) return (reg(i2c(kI2cSr1)) & kSr1Af) ? I2cResult::kNack : I2cResult::kTimeout;
  readOnce(i2c(kI2cSr2));  // reading SR1 then SR2 clears ADDR
  return I2cResult::kOk;
}

I2cResult I2c1Bus::write(uint8_t addr, uint8_t r, const uint8_t* data, size_t n) {
  if (n == 0 || n > firmware::kMaxI2cTransfer) return I2cResult::kBadLength;
  const uint32_t t0 = clock_.micros();
  if (reg(i2c(kI2cSr2)) & kSr2Busy) {
    if (!recover()) return I2cResult::kTimeout;
  }
  // START, address + W, register, data, STOP.
  const I2cResult s = start(static_cast<uint8_t>(addr << 1), t0);
  if (s != I2cResult::kOk) return fail(s);
  for (size_t i = 0; i <= n; ++i) {
    if (!waitSr1(kSr1Txe, t0)) return fail(I2cResult::kTimeout);
    reg(i2c(kI2cDr)) = i == 0 ? r : data[i - 1];
  }
  if (!waitSr1(kSr1Btf, t0)) return fail(I2cResult::kTimeout);
  reg(i2c(kI2cCr1)) |= kCr1Stop;
  return I2cResult::kOk;
}

I2cResult I2c1Bus::read(uint8_t addr, uint8_t r, uint8_t* out, size_t n) {
  if (n == 0 || n > firmware::kMaxI2cTransfer) return I2cResult::kBadLength;
  const uint32_t t0 = clock_.micros();
  if (reg(i2c(kI2cSr2)) & kSr2Busy) {
    if (!recover()) return I2cResult::kTimeout;
  }
  // Register pointer: START, address + W, register.
  I2cResult s = start(static_cast<uint8_t>(addr << 1), t0);
  if (s != I2cResult::kOk) return fail(s);
  if (!waitSr1(kSr1Txe, t0)) return fail(I2cResult::kTimeout);
  reg(i2c(kI2cDr)) = r;
  if (!waitSr1(kSr1Btf, t0)) return fail(I2cResult::kTimeout);
  // Repeated START, address + R; ACK every byte but the last, STOP before the last.
  reg(i2c(kI2cCr1)) |= kCr1Ack;
  if (n == 1) {
    reg(i2c(kI2cCr1)) |= kCr1Start;
    if (!waitSr1(kSr1Sb, t0)) return fail(I2cResult::kTimeout);
    reg(i2c(kI2cDr)) = static_cast<uint8_t>((addr << 1) | 1);
    if (!waitSr1(kSr1Addr, t0)) return fail(I2cResult::kNack);
    reg(i2c(kI2cCr1)) &= ~kCr1Ack;
    readOnce(i2c(kI2cSr2));
    reg(i2c(kI2cCr1)) |= kCr1Stop;
    if (!waitSr1(kSr1Rxne, t0)) return fail(I2cResult::kTimeout);
    out[0] = static_cast<uint8_t>(reg(i2c(kI2cDr)));
    return I2cResult::kOk;
  }
  s = start(static_cast<uint8_t>((addr << 1) | 1), t0);
  if (s != I2cResult::kOk) return fail(s);
  for (size_t i = 0; i < n; ++i) {
    if (i == n - 1) {
      reg(i2c(kI2cCr1)) &= ~kCr1Ack;
      reg(i2c(kI2cCr1)) |= kCr1Stop;
    }
    if (!waitSr1(kSr1Rxne, t0)) return fail(I2cResult::kTimeout);
    out[i] = static_cast<uint8_t>(reg(i2c(kI2cDr)));
  }
  return I2cResult::kOk;
}

}  // namespace stm32
