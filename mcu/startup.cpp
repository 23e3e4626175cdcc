// Vector table and reset handler of the bare-metal image (STM32F405 / Cortex-M4F).
// The reset handler enables the FPU first (CPACR), in assembly, because the compiler may
// use VFP registers in any C++ code, including the .data/.bss set-up loops.
#include <stdint.h>

#include "semihosting.h"

extern "C" {
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void resetAfterFpu();
void SysTick_Handler();
}

namespace {

void faultHandler() {
  mcu::semihostWrite("$PCEfault*\r\n");
  mcu::semihostExit(false);
}

}  // namespace

extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  // CPACR (0xE000ED88): full access to CP10 and CP11, then barriers so the next
  // instruction already sees the FPU enabled.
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
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int rc = main();
  mcu::semihostExit(rc == 0);
}

// Cortex-M4 core vectors (the STM32 peripheral interrupts are not used).
__attribute__((section(".isr_vector"), used)) void (*const kVectorTable[16])() = {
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
};
