// ARM semihosting (bkpt 0xAB) calls the image needs: text out and exit. QEMU answers
// them with -semihosting-config enable=on,target=native.
#pragma once

namespace mcu {

// SYS_WRITE0: a NUL-terminated string to the host's console.
void semihostWrite(const char* text);
// SYS_EXIT with ADP_Stopped_ApplicationExit (QEMU exits 0) or RunTimeErrorUnknown (1).
[[noreturn]] void semihostExit(bool success);

}  // namespace mcu
