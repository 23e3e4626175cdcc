// libFuzzer target: the driver's stamp mapper (imu_board_core, stamp_mapper.h) on any
// sequence of samples. Each 6 input bytes are one sample: a board-clock step (uint16,
// scaled by the first byte's choice of 1, 100 or 10000 us, or a raw 32-bit ts when the
// step's top bit is set: resets, wraps, leaps) and a host receive delay (int16 ms around
// the step, negative = the host clock stepped back); every 64th byte pattern calls
// reset(). Host time starts at the first input byte's choice of 0 or a ROS wall time
// (1.7e9 s, where one nanosecond is below a double's resolution). Checks:
// - every stamp is finite and strictly greater than the previous one, whatever the
//   board or host clock does (ROS consumers take equal stamps for duplicates);
// - after reset() the next sample starts over without being counted as a reset;
// - the reset count only grows, by one at most per sample; the drift and the applied
//   offset stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "imu_board_driver/stamp_mapper.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t mode = data[0];
  const double unit_us = mode % 3 == 0 ? 1.0 : mode % 3 == 1 ? 100.0 : 10000.0;
  double host_s = (mode & 0x80) ? 1.7e9 : 0.0;
  imu_board::StampMapper mapper;
  uint32_t ts = 0;
  bool have_last = false, after_reset = false;
  double last = 0.0;
  uint64_t resets = 0;
  for (std::size_t i = 1; i + 6 <= size; i += 6) {
    uint16_t step;
    int16_t delay_ms;
    uint16_t raw_hi;
    std::memcpy(&step, data + i, 2);
    std::memcpy(&delay_ms, data + i + 2, 2);
    std::memcpy(&raw_hi, data + i + 4, 2);
    if (raw_hi == 0xFFFF) {  // the host clock jumped: the caller resets the mapper
      mapper.reset();
      after_reset = true;
      have_last = false;
    }
    double step_s;
    if (step & 0x8000) {
      const uint32_t next = (static_cast<uint32_t>(raw_hi) << 16) | (step & 0x7FFF);
      step_s = static_cast<double>(static_cast<uint32_t>(next - ts)) * 1e-6;
      ts = next;
    } else {
      const uint32_t d = static_cast<uint32_t>(step * unit_us);
      ts += d;
      step_s = d * 1e-6;
    }
    host_s += step_s + delay_ms * 1e-3;
    const double stamp = mapper.map(ts, host_s);
    require(std::isfinite(stamp));
    if (have_last) require(stamp > last);
    if (after_reset) {
      require(mapper.lastWasReset() && mapper.resetCount() == resets);
      after_reset = false;
    }
    require(mapper.resetCount() == resets || mapper.resetCount() == resets + 1);
    resets = mapper.resetCount();
    require(std::isfinite(mapper.driftPpm()) && std::isfinite(mapper.appliedOffsetS()));
    last = stamp;
    have_last = true;
  }
  return 0;
}
