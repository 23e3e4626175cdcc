// STM32F405 peripheral registers the firmware uses (reference manual RM0090).
#pragma once

#include <stdint.h>

namespace stm32 {

inline volatile uint32_t& reg(uint32_t address) { return *reinterpret_cast<volatile uint32_t*>(address); }
// A read for its side effect only (clearing a status flag).
inline void readOnce(uint32_t address) {
  const uint32_t v = reg(address);
  (void)v;
}

// RCC (RM0090 section 7.3)
constexpr uint32_t kRcc = 0x40023800;
constexpr uint32_t kRccCr = kRcc + 0x00, kRccPllCfgr = kRcc + 0x04, kRccCfgr = kRcc + 0x08;
constexpr uint32_t kRccAhb1Enr = kRcc + 0x30, kRccApb1Enr = kRcc + 0x40, kRccApb2Enr = kRcc + 0x44;
constexpr uint32_t kRccApb1Rstr = kRcc + 0x20;
constexpr uint32_t kFlashAcr = 0x40023C00;

// GPIO (section 8.4)
constexpr uint32_t kGpioA = 0x40020000, kGpioB = 0x40020400;
constexpr uint32_t kModer = 0x00, kOtyper = 0x04, kOspeedr = 0x08, kPupdr = 0x0C, kIdr = 0x10,
                   kBsrr = 0x18, kAfrl = 0x20, kAfrh = 0x24;

// TIM2 (section 18.4)
constexpr uint32_t kTim2 = 0x40000000;
constexpr uint32_t kTimCr1 = 0x00, kTimDier = 0x0C, kTimSr = 0x10, kTimEgr = 0x14, kTimCnt = 0x24, kTimPsc = 0x28, kTimArr = 0x2C;

// USART (section 30.6)
constexpr uint32_t kUsart1 = 0x40011000, kUsart2 = 0x40004400;
constexpr uint32_t kUsartSr = 0x00, kUsartDr = 0x04, kUsartBrr = 0x08, kUsartCr1 = 0x0C;
constexpr uint32_t kSrRxne = 1u << 5, kSrTxe = 1u << 7, kSrOre = 1u << 3;
constexpr uint32_t kCr1Ue = 1u << 13, kCr1Te = 1u << 3, kCr1Re = 1u << 2, kCr1Rxneie = 1u << 5,
                   kCr1Txeie = 1u << 7;

// I2C1 (section 27.6)
constexpr uint32_t kI2c1 = 0x40005400;
constexpr uint32_t kI2cCr1 = 0x00, kI2cCr2 = 0x04, kI2cDr = 0x10, kI2cSr1 = 0x14, kI2cSr2 = 0x18,
                   kI2cCcr = 0x1C, kI2cTrise = 0x20;

// Cortex-M4 core
constexpr uint32_t kNvicIser0 = 0xE000E100;
constexpr uint32_t kSysTickCsr = 0xE000E010, kSysTickRvr = 0xE000E014, kSysTickCvr = 0xE000E018;
constexpr uint32_t kIrqUsart1 = 37, kIrqUsart2 = 38;

// Clocks after initClocks(): 168 MHz core, APB1 42 MHz (timers 84 MHz), APB2 84 MHz.
constexpr uint32_t kCoreHz = 168000000, kApb1Hz = 42000000, kApb2Hz = 84000000;

}  // namespace stm32
