#include "semihosting.h"

#include <stdint.h>

namespace mcu {
namespace {

uintptr_t semihostCall(uintptr_t op, uintptr_t arg) {
  register uintptr_t r0 __asm("r0") = op;
  register uintptr_t r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

constexpr uintptr_t kSysWrite0 = 0x04;
constexpr uintptr_t kSysExit = 0x18;
constexpr uintptr_t kApplicationExit = 0x20026;
constexpr uintptr_t kRunTimeErrorUnknown = 0x20023;

}  // namespace

void semihostWrite(const char* text) { semihostCall(kSysWrite0, reinterpret_cast<uintptr_t>(text)); }

void semihostExit(bool success) {
  semihostCall(kSysExit, success ? kApplicationExit : kRunTimeErrorUnknown);
  for (;;) {
  }
}

}  // namespace mcu
