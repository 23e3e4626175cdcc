// The STM32F405's clock tree, pins, TIM2 (the board clock ts, 1 MHz), SysTick (core
// cycles, for the loop's cost), USART1 (the protocol, interrupt-driven ring buffers)
// and USART2 (the emulation link, polled).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "firmware/clock.h"
#include "firmware/emu_i2c_bus.h"

namespace stm32 {

// HSE 8 MHz -> PLL 168 MHz, flash wait states, bus prescalers. Every wait is bounded:
// returns false (HSI 16 MHz kept) when the oscillator or PLL does not come up.
bool initClocks();
// TIM2 as a free-running 32-bit microsecond counter.
void initTim2();
uint32_t micros();
// SysTick as a free-running core-cycle counter (wraps counted in SysTick_Handler)
// whose wrap every wake_period_us is also the loop's wake-up. Not TIM3: QEMU 7.2's
// STM32 timer model re-arms an expired alarm at its old expiry, so its update
// interrupt came a few times a second instead of every period.
void initCycles(uint32_t wake_period_us);
uint32_t cycles();

// USART1 on PA9 (TX) / PA10 (RX), 8N1 at baud, RX and TX through interrupt ring buffers.
void initUsart1(uint32_t baud);
// Queues a whole frame, or nothing (counted) when the TX ring has no room for it.
bool usart1Write(const char* data, size_t n);
// Moves queued bytes into the transmitter while it is free. The TXE interrupt does
// this on the chip; QEMU 7.2's USART model raises no TXE interrupt (only RXNE), so the
// main loop also pumps while it waits for the next sample.
void usart1Pump();
// The next received byte, -1 when none.
int usart1Read();
uint32_t usart1Dropped();  // frames not queued
uint32_t usart1Overruns();  // RX bytes lost

// WFI until deadline_us (TIM2) has passed or an interrupt came (SysTick's wrap, a
// command byte), without the race of a check followed by WFI.
void sleepUntil(uint32_t deadline_us);
// WFI until deadline_us (TIM2) or an earlier interrupt, without the race of a check
// followed by WFI; the period timer is restarted to end at the deadline.
void sleepUntil(uint32_t deadline_us);
// USART2 on PA2 / PA3, RX by interrupt: the emulation link's byte transport.
void initUsart2(uint32_t baud);

class Tim2Clock : public firmware::Clock {
 public:
  uint32_t micros() override { return stm32::micros(); }
};

class Usart2Link : public firmware::ByteLink {
 public:
  void send(const uint8_t* data, size_t n) override;
  int receive() override;
};

}  // namespace stm32
