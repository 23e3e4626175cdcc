#include "hw.h"

#include "registers.h"

#ifndef FIRMWARE_TIMER_CLOCK_HZ
#define FIRMWARE_TIMER_CLOCK_HZ 84000000  // APB1 timer clock after initClocks()
#endif

namespace stm32 {
namespace {

constexpr size_t kTxSize = 4096, kRxSize = 512;  // powers of two
volatile uint8_t g_tx[kTxSize];
volatile uint8_t g_rx[kRxSize];
volatile uint32_t g_tx_head = 0, g_tx_tail = 0, g_rx_head = 0, g_rx_tail = 0;
volatile uint32_t g_dropped = 0, g_overruns = 0;
volatile uint32_t g_cycle_wraps = 0;
constexpr size_t kRx2Size = 256;
volatile uint8_t g_rx2[kRx2Size];
volatile uint32_t g_rx2_head = 0, g_rx2_tail = 0;
constexpr uint32_t kSysTickMaxReload = 0x00FFFFFF;
volatile uint32_t g_systick_reload = kSysTickMaxReload;
uint32_t g_last_cycles = 0;  // cycles() runs in the main loop only

bool waitFor(uint32_t address, uint32_t mask, uint32_t value) {
  for (uint32_t i = 0; i < 1000000; ++i)
    if ((reg(address) & mask) == value) return true;
  return false;
}

// Pin n of a GPIO port to alternate function af.
void alternate(uint32_t port, int n, uint32_t af, bool open_drain) {
  reg(port + kModer) = (reg(port + kModer) & ~(3u << (2 * n))) | (2u << (2 * n));
  reg(port + kOspeedr) |= 3u << (2 * n);
  if (open_drain) reg(port + kOtyper) |= 1u << n;
  const uint32_t afr = port + (n < 8 ? kAfrl : kAfrh);
  const int shift = 4 * (n % 8);
  reg(afr) = (reg(afr) & ~(0xFu << shift)) | (af << shift);
}

uint32_t brr(uint32_t pclk_hz, uint32_t baud) {
  // Oversampling by 16: BRR = pclk / baud, rounded (mantissa and 4-bit fraction).
  return (pclk_hz + baud / 2) / baud;
}

}  // namespace

bool initClocks() {
  // HSE on, PLL: 8 MHz / M 8 * N 336 / P 2 = 168 MHz (Q 7: 48 MHz for USB).
  reg(kRccCr) |= 1u << 16;
  if (!waitFor(kRccCr, 1u << 17, 1u << 17)) return false;
  reg(kRccPllCfgr) = 8u | (336u << 6) | (0u << 16) | (1u << 22) | (7u << 24);
  reg(kRccCr) |= 1u << 24;
  if (!waitFor(kRccCr, 1u << 25, 1u << 25)) return false;
  // 5 flash wait states at 168 MHz, caches and prefetch; APB1 /4, APB2 /2; switch to PLL.
  reg(kFlashAcr) = 5u | (1u << 8) | (1u << 9) | (1u << 10);
  reg(kRccCfgr) = (reg(kRccCfgr) & ~0xFCF3u) | (5u << 10) | (4u << 13) | 2u;
  return waitFor(kRccCfgr, 0xCu, 0x8u);
}

void initTim2() {
  // 1 MHz from the timer clock, counting up over the full 32 bits.
  reg(kRccApb1Enr) |= 1u << 0;
  reg(kTim2 + kTimPsc) = FIRMWARE_TIMER_CLOCK_HZ / 1000000 - 1;
  reg(kTim2 + kTimArr) = 0xFFFFFFFF;
  reg(kTim2 + kTimEgr) = 1;  // load the prescaler
  reg(kTim2 + kTimCr1) = 1;
}

uint32_t micros() { return reg(kTim2 + kTimCnt); }

void initCycles(uint32_t wake_period_us) {
  // One wrap per wake_period_us of core cycles (at most the 24-bit counter's range).
  const uint64_t reload = static_cast<uint64_t>(kCoreHz) * wake_period_us / 1000000u - 1;
  g_systick_reload = reload < kSysTickMaxReload ? static_cast<uint32_t>(reload) : kSysTickMaxReload;
  reg(kSysTickRvr) = g_systick_reload;
  reg(kSysTickCvr) = 0;
  reg(kSysTickCsr) = 0x7;  // core clock, interrupt on wrap, enabled
}

uint32_t cycles() {
  uint32_t wraps, value;
  do {
    wraps = g_cycle_wraps;
    value = reg(kSysTickCvr);
  } while (wraps != g_cycle_wraps);
  uint32_t c = wraps * (g_systick_reload + 1) + (g_systick_reload - value);
  // The count never goes back: a reload read before its interrupt has counted it
  // (QEMU raises the interrupt some time after the counter reloads) is one wrap more.
  if (static_cast<int32_t>(c - g_last_cycles) < 0) c += g_systick_reload + 1;
  g_last_cycles = c;
  return c;
}

void initUsart1(uint32_t baud) {
  reg(kRccAhb1Enr) |= 1u << 0;
  reg(kRccApb2Enr) |= 1u << 4;
  alternate(kGpioA, 9, 7, false);
  alternate(kGpioA, 10, 7, false);
  reg(kUsart1 + kUsartBrr) = brr(kApb2Hz, baud);
  reg(kUsart1 + kUsartCr1) = kCr1Ue | kCr1Te | kCr1Re | kCr1Rxneie;
  reg(kNvicIser0 + 4 * (kIrqUsart1 / 32)) = 1u << (kIrqUsart1 % 32);
}

bool usart1Write(const char* data, size_t n) {
  // Whole frames only: a frame that does not fit is dropped, never cut.
  const uint32_t used = g_tx_head - g_tx_tail;
  if (n > kTxSize - used) {
    g_dropped = g_dropped + 1;
    return false;
  }
  uint32_t head = g_tx_head;
  for (size_t i = 0; i < n; ++i) g_tx[head++ & (kTxSize - 1)] = static_cast<uint8_t>(data[i]);
  g_tx_head = head;
  reg(kUsart1 + kUsartCr1) |= kCr1Txeie;  // the interrupt drains it
  return true;
}

void usart1Pump() {
  // With USART1's interrupt masked, so that the handler and this never share a byte.
  __asm volatile("cpsid i" ::: "memory");
  while ((reg(kUsart1 + kUsartSr) & kSrTxe) && g_tx_tail != g_tx_head) {
    reg(kUsart1 + kUsartDr) = g_tx[g_tx_tail & (kTxSize - 1)];
    g_tx_tail = g_tx_tail + 1;
  }
  __asm volatile("cpsie i" ::: "memory");
}

int usart1Read() {
  if (g_rx_head == g_rx_tail) return -1;
  const uint8_t b = g_rx[g_rx_tail & (kRxSize - 1)];
  g_rx_tail = g_rx_tail + 1;
  return b;
}

uint32_t usart1Dropped() { return g_dropped; }
uint32_t usart1Overruns() { return g_overruns; }

void sleepUntil(uint32_t deadline_us) {
  // Interrupts masked from the check to the WFI: one that comes in between stays
  // pending and ends the WFI at once (it is taken after cpsie) instead of being lost.
  __asm volatile("cpsid i" ::: "memory");
  if (static_cast<int32_t>(deadline_us - micros()) > 0) __asm volatile("wfi" ::: "memory");
  __asm volatile("cpsie i" ::: "memory");
}

void initUsart2(uint32_t baud) {
  reg(kRccAhb1Enr) |= 1u << 0;
  reg(kRccApb1Enr) |= 1u << 17;
  alternate(kGpioA, 2, 7, false);
  alternate(kGpioA, 3, 7, false);
  reg(kUsart2 + kUsartBrr) = brr(kApb1Hz, baud);
  reg(kUsart2 + kUsartCr1) = kCr1Ue | kCr1Te | kCr1Re | kCr1Rxneie;
  reg(kNvicIser0 + 4 * (kIrqUsart2 / 32)) = 1u << (kIrqUsart2 % 32);
}

void Usart2Link::send(const uint8_t* data, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    if (!waitFor(kUsart2 + kUsartSr, kSrTxe, kSrTxe)) return;
    reg(kUsart2 + kUsartDr) = data[i];
  }
}

int Usart2Link::receive() {
  // From the RX ring the interrupt fills; when empty, sleep until the next interrupt
  // (a byte, or SysTick's wrap that bounds the wait), checked with interrupts masked
  // so that a byte arriving after the check ends the WFI instead of being slept over.
  // Under QEMU a sleeping core leaves the emulator's event loop free for the next byte.
  __asm volatile("cpsid i" ::: "memory");
  if (g_rx2_head == g_rx2_tail) __asm volatile("wfi" ::: "memory");
  __asm volatile("cpsie i" ::: "memory");
  if (g_rx2_head == g_rx2_tail) return -1;
  const uint8_t b = g_rx2[g_rx2_tail & (kRx2Size - 1)];
  g_rx2_tail = g_rx2_tail + 1;
  return b;
}

}  // namespace stm32

extern "C" void SysTick_Handler() { stm32::g_cycle_wraps = stm32::g_cycle_wraps + 1; }

extern "C" void USART2_IRQHandler() {
  using namespace stm32;
  const uint32_t sr = reg(kUsart2 + kUsartSr);
  if (sr & (kSrRxne | kSrOre)) {
    const uint8_t b = static_cast<uint8_t>(reg(kUsart2 + kUsartDr));
    if (g_rx2_head - g_rx2_tail < kRx2Size) {
      g_rx2[g_rx2_head & (kRx2Size - 1)] = b;
      g_rx2_head = g_rx2_head + 1;
    }
  }
}

extern "C" void USART1_IRQHandler() {
  using namespace stm32;
  const uint32_t sr = reg(kUsart1 + kUsartSr);
  // Received bytes into the RX ring (a full ring loses the byte, counted).
  if (sr & (kSrRxne | kSrOre)) {
    const uint8_t b = static_cast<uint8_t>(reg(kUsart1 + kUsartDr));
    if (sr & kSrOre) g_overruns = g_overruns + 1;
    if (g_rx_head - g_rx_tail < kRxSize) {
      g_rx[g_rx_head & (kRxSize - 1)] = b;
      g_rx_head = g_rx_head + 1;
    } else {
      g_overruns = g_overruns + 1;
    }
  }
  // Transmit while the data register is empty; stop the interrupt when the ring is.
  if (reg(kUsart1 + kUsartCr1) & kCr1Txeie) {
    while ((reg(kUsart1 + kUsartSr) & kSrTxe) && g_tx_tail != g_tx_head) {
      reg(kUsart1 + kUsartDr) = g_tx[g_tx_tail & (kTxSize - 1)];
      g_tx_tail = g_tx_tail + 1;
    }
    if (g_tx_tail == g_tx_head) reg(kUsart1 + kUsartCr1) &= ~kCr1Txeie;
  }
}
