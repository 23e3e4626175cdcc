// Host reference: the very code of the image (core_run.h over the same embedded input,
// Scalar = float) built with the host compiler; the frames go to stdout.
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "core_run.h"

int main() {
  auto sink = [](const char* frame) { fwrite(frame, 1, strlen(frame), stdout); };
  mcu::RunTicks spent;
  const bool ok = mcu::runAll(sink, [] { return uint64_t{0}; }, &spent);
  return ok ? 0 : 1;
}
