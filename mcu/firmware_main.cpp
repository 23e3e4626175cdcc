// The image's main: runs the cores (core_run.h), writes the result frames over
// semihosting and, as an L frame, the SysTick ticks each part took plus a calibration
// loop of a known instruction count. Under `qemu -icount shift=0` the virtual clock
// advances exactly one step per instruction, so ticks / (ticks per instruction of the
// calibration loop) is the instruction count of each part (scripts/mcu.sh does that).
#include <stdint.h>

#include "core_run.h"
#include "semihosting.h"

namespace {

// SysTick, counting the core clock with a 24-bit reload; wraps counted in the handler.
volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018);
constexpr uint32_t kReload = 0x00FFFFFF;
volatile uint32_t g_wraps = 0;

void startTicks() {
  *kSystRvr = kReload;
  *kSystCvr = 0;
  *kSystCsr = 0x7;  // core clock, interrupt on wrap, enabled
}

uint64_t ticks() {
  uint32_t wraps, value;
  do {
    wraps = g_wraps;
    value = *kSystCvr;
  } while (wraps != g_wraps);
  return static_cast<uint64_t>(wraps) * (kReload + 1) + (kReload - value);
}

// Exactly 2 instructions (subs, bne) per iteration.
__attribute__((noinline)) void spin(uint32_t iterations) {
  __asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(iterations)
      :
      : "cc");
}

void writeFrame(const char* frame) { mcu::semihostWrite(frame); }

}  // namespace

extern "C" void SysTick_Handler() { g_wraps = g_wraps + 1; }

int main() {
  startTicks();
  mcu::RunTicks spent;
  // Lambdas, not function pointers: direct calls keep the call graph (stack depth) exact.
  auto sink = [](const char* frame) { writeFrame(frame); };
  const bool ok = mcu::runAll(sink, [] { return ticks(); }, &spent);

  constexpr uint32_t kSpinIterations = 1000000;
  const uint64_t s0 = ticks();
  spin(kSpinIterations);
  const uint64_t spin_ticks = ticks() - s0;

  imu_board::DataFrameWriter w;
  w.addInt("mahony_ticks", static_cast<int64_t>(spent.mahony));
  w.addInt("decoupled_ticks", static_cast<int64_t>(spent.decoupled));
  w.addInt("altitude_ticks", static_cast<int64_t>(spent.altitude));
  w.addInt("mahony_6d_ticks", static_cast<int64_t>(spent.mahony_6d));
  w.addInt("imu_samples", mcu::kImuSamples);
  w.addInt("alt_events", mcu::kAltEventCount);
  w.addInt("spin_ticks", static_cast<int64_t>(spin_ticks));
  w.addInt("spin_instructions", 2 * static_cast<int64_t>(kSpinIterations));
  char frame[300];
  if (imu_board::encodeFrame(frame, sizeof(frame), 'P', 'C', 'L', w.payload(), w.size(), true, true) > 0)
    writeFrame(frame);
  return ok ? 0 : 1;
}
