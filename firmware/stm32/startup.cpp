// Vector table and reset handler of the firmware (STM32F405 / Cortex-M4F). As in
// mcu/startup.cpp the FPU is enabled first, in assembly (the compiler may use VFP
// registers in any C++ code); then the stack below the current one is painted, so
// that stackHighWater() can tell how deep it ever went.
#include <stdint.h>

#include "stack_paint.h"

extern "C" {
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void resetAfterFpu();
void SysTick_Handler();
void USART1_IRQHandler();
void USART2_IRQHandler();
}

namespace {

constexpr uint32_t kPaint = 0xC5ACCE55;

// Faults: park the core (the watchdog of a real board would reset it).
void faultHandler() {
  for (;;) {
  }
}

}  // namespace

namespace stm32 {

uint32_t stackSize() { return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) - reinterpret_cast<uintptr_t>(&_ebss)); }

uint32_t stackHighWater() {
  // The first word above .bss that lost its paint marks the deepest stack use.
  const uint32_t* p = &_ebss;
  while (p < &_estack && *p == kPaint) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) - reinterpret_cast<uintptr_t>(p));
}

}  // namespace stm32

extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  // CPACR (0xE000ED88): full access to CP10 and CP11, barriers, then C++.
  __asm volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b resetAfterFpu\n");
}

extern "C" __attribute__((noreturn)) void resetAfterFpu() {
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  // Paint from the end of .bss up to 64 bytes below this frame.
  uint32_t here;
  __asm volatile("mov %0, sp" : "=r"(here));
  for (uint32_t* p = &_ebss; reinterpret_cast<uintptr_t>(p) + 64 < here; ++p) *p = kPaint;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) {
  }
}

// Cortex-M4 core vectors, then the STM32F405's 82 peripheral interrupts (RM0090
// table 61); SysTick, USART1 (37) and USART2 (38) are used.
__attribute__((section(".isr_vector"), used)) void (*const kVectorTable[16 + 82])() = {
    reinterpret_cast<void (*)()>(&_estack),
    Reset_Handler,
    faultHandler,  // NMI
    faultHandler,  // HardFault
    faultHandler,  // MemManage
    faultHandler,  // BusFault
    faultHandler,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    faultHandler,  // SVCall
    faultHandler,  // DebugMonitor
    nullptr,
    faultHandler,  // PendSV
    SysTick_Handler,
#define FW_NONE4 nullptr, nullptr, nullptr, nullptr
    FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4,  // IRQ 0..27
    nullptr,            // IRQ 28 (TIM2)
    FW_NONE4, FW_NONE4,  // IRQ 29..36
    USART1_IRQHandler,  // IRQ 37
    USART2_IRQHandler,  // IRQ 38
    FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4, FW_NONE4,
    nullptr, nullptr, nullptr,  // IRQ 39..81
#undef FW_NONE4
};
