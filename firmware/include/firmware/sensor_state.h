// A sensor's state as the `st` status field reports it (board-protocol.md section 4,
// thesis table 12). PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/i2c_bus.h"

namespace firmware {

enum class SensorState : char {
  kNotInitialised = '0',
  kConfigured = '1',
  kConnected = '2',  // answers with the right ID, not configured yet
  kWorking = '5',    // readings arrive
  kError = 'A',      // wrong ID, a configuration that does not read back, failed reads
  kNotFound = 'B',   // does not answer its address
};

// State after a failed probe: an absent chip (no acknowledge, silent bus) is not
// found; anything else is an error.
inline SensorState probeFailure(I2cResult r) {
  return (r == I2cResult::kNack || r == I2cResult::kTimeout) ? SensorState::kNotFound
                                                             : SensorState::kError;
}

// Big- and little-endian 16-bit registers.
inline int16_t be16(const uint8_t* p) { return static_cast<int16_t>((p[0] << 8) | p[1]); }
inline int16_t le16(const uint8_t* p) { return static_cast<int16_t>((p[1] << 8) | p[0]); }

}  // namespace firmware
