// The stack's high-water mark: the reset handler paints the free RAM above .bss, the
// deepest word that lost its paint tells how far the stack has ever grown.
#pragma once

#include <stdint.h>

namespace stm32 {

uint32_t stackHighWater();  // bytes below the top of RAM ever used by the stack
uint32_t stackSize();       // bytes between .bss and the top of RAM

}  // namespace stm32
