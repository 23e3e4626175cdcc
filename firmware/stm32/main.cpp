// The firmware's main: clocks, TIM2 (ts), USART1 (protocol), the I2C backend (I2C1 on
// the board, the USART2 link to the sensor server under emulation), then the loop at
// the IMU rate: one BoardLoop::step per period of TIM2, command bytes in between. An
// L frame reports the loop's cost once after a second and then every 10 s:
//   steps, cyc_mean/cyc_max (core cycles per step without the emulated link's
//   waits), i2c_us_mean (bus time the same transfers take at 400 kHz), late steps,
//   dropped frames, the stack's high-water mark, spin_cyc (cycles of 2 000 000 known
//   instructions: under QEMU -icount this converts cycles into instructions).
#include <stdint.h>

#include "firmware/board_loop.h"
#include "firmware/emu_i2c_bus.h"
#include "hw.h"
#include "i2c1_bus.h"
#include "stack_paint.h"

#ifndef FIRMWARE_EMULATED
#define FIRMWARE_EMULATED 0
#endif
#ifndef FIRMWARE_LINK_TIMEOUT_US
#define FIRMWARE_LINK_TIMEOUT_US 3000  // us a transaction may wait for the sensor server
#endif
#ifndef FIRMWARE_MAX_LAG_US
#define FIRMWARE_MAX_LAG_US 0  // us behind schedule the loop still catches up; 0: 10 periods
#endif
#ifndef FIRMWARE_BAUD
#define FIRMWARE_BAUD 921600
#endif

namespace {

class UsartSink : public firmware::FrameSink {
 public:
  void write(const char* data, size_t n) override { stm32::usart1Write(data, n); }
};

class Tim2CycleClock : public firmware::Clock {
 public:
  uint32_t micros() override { return stm32::micros(); }
  uint32_t cycles() override { return stm32::cycles(); }
};

// Exactly 2 instructions (subs, bne) per iteration, as mcu/firmware_main.cpp.
__attribute__((noinline)) void spin(uint32_t iterations) {
  __asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(iterations)
      :
      : "cc");
}

struct Cost {
  uint32_t steps = 0, late = 0;
  uint64_t cycles = 0;
  uint32_t max_cycles = 0;
  uint64_t bus_bits = 0;
};

Tim2CycleClock g_clock;
UsartSink g_sink;
#if FIRMWARE_EMULATED
stm32::Usart2Link g_link;
firmware::EmuI2cBus g_bus(g_link, g_clock, FIRMWARE_LINK_TIMEOUT_US);
#else
stm32::I2c1Bus g_bus(g_clock);
#endif
firmware::BoardLoop g_loop(g_bus, g_clock, g_sink);

uint32_t linkCycles() {
#if FIRMWARE_EMULATED
  return g_bus.waitedCycles();
#else
  return 0;
#endif
}

uint32_t busBits() {
#if FIRMWARE_EMULATED
  return g_bus.busBits();
#else
  return 0;
#endif
}

void reportCost(const Cost& c, uint32_t spin_cycles) {
  imu_board::DataFrameWriter w;
  const uint32_t steps = c.steps ? c.steps : 1;
  w.addInt("steps", c.steps);
  w.addInt("cyc_mean", static_cast<int64_t>(c.cycles / steps));
  w.addInt("cyc_max", c.max_cycles);
  w.addInt("i2c_us_mean", static_cast<int64_t>(c.bus_bits * 5 / 2 / steps));  // 2.5 us per bit
  w.addInt("late", c.late);
  w.addInt("tx_dropped", stm32::usart1Dropped());
  w.addInt("stack_used", stm32::stackHighWater());
  w.addInt("stack_size", stm32::stackSize());
  w.addInt("spin_cyc", spin_cycles);
  g_loop.sendText('L', w.payload(), w.size());
}

}  // namespace

int main() {
  stm32::initClocks();
  const uint32_t period_us = 1000000u / FIRMWARE_IMU_RATE_HZ;
  stm32::initTim2();
  stm32::initCycles(period_us);  // its wrap once per period wakes the loop
  stm32::initUsart1(FIRMWARE_BAUD);
#if FIRMWARE_EMULATED
  stm32::initUsart2(FIRMWARE_BAUD);
#else
  g_bus.init();
#endif

  // Cycles of a known instruction count (the cost report's conversion).
  const uint32_t s0 = stm32::cycles();
  spin(1000000);
  const uint32_t spin_cycles = stm32::cycles() - s0;

  g_loop.start(stm32::micros());
  const uint32_t max_lag_us = FIRMWARE_MAX_LAG_US ? FIRMWARE_MAX_LAG_US : 10 * period_us;
  uint32_t next_us = stm32::micros() + period_us;
  uint32_t report_at_step = FIRMWARE_IMU_RATE_HZ;  // first report after a second
  Cost cost;
  for (;;) {
    // Commands between samples.
    for (int b = stm32::usart1Read(); b >= 0; b = stm32::usart1Read()) g_loop.receive(static_cast<char>(b), stm32::micros());
    const uint32_t now = stm32::micros();
    if (firmware::elapsedUs(now, next_us) < 0) {
      // Send what is queued, then sleep until the sample is due (or a command byte).
      stm32::usart1Pump();
      stm32::sleepUntil(next_us);
      continue;
    }

    // One sample: its cost without the emulated link's waits.
    const uint32_t c0 = stm32::cycles(), l0 = linkCycles(), b0 = busBits();
    g_loop.step(now);
    const uint32_t spent = (stm32::cycles() - c0) - (linkCycles() - l0);
    stm32::usart1Pump();  // also when the next step is due at once (catching up)
    ++cost.steps;
    cost.cycles += spent;
    cost.bus_bits += busBits() - b0;
    if (spent > cost.max_cycles) cost.max_cycles = spent;

    // The next period; behind by more than the lag the loop catches up (a stalled link),
    // start again from now.
    next_us += period_us;
    if (firmware::elapsedUs(stm32::micros(), next_us) > static_cast<int32_t>(max_lag_us)) {
      next_us = stm32::micros() + period_us;
      ++cost.late;
    }
    if (cost.steps == report_at_step) {
      reportCost(cost, spin_cycles);
      cost = Cost();
      report_at_step = 10 * FIRMWARE_IMU_RATE_HZ;
    }
  }
}
