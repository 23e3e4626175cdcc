// Microsecond clock of the board (TIM2 at 1 MHz on the STM32F4, a fake on the host).
// PORTABLE. Drivers use it only for the datasheets' waits (conversion times, a
// self-test measurement), always bounded.
#pragma once

#include <stdint.h>

namespace firmware {

class Clock {
 public:
  // Free-running microseconds, wrapping at 2^32.
  virtual uint32_t micros() { return 0; }
  // Free-running core cycles (SysTick-extended on the STM32F4, 0 where unknown), for
  // the loop's cost: the time a backend spends waiting is taken out of it.
  virtual uint32_t cycles() { return 0; }
  // Busy-waits us microseconds (wrap-safe).
  void waitUs(uint32_t us) {
    const uint32_t start = micros();
    while (micros() - start < us) {
    }
  }

 protected:
  ~Clock() = default;
};

// a - b in microseconds as a signed interval (wrap-safe for |a - b| < 2^31).
inline int32_t elapsedUs(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b); }

}  // namespace firmware
