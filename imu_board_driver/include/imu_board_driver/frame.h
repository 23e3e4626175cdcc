// One decoded frame of the board's ASCII protocol (board-protocol.md section 1).
// Fixed size and trivially copyable so that decoding never allocates per frame.
#pragma once

#include <cstdint>
#include <string_view>

namespace imu_board {

// Largest payload the protocol allows (board-protocol.md section 1: 0..240 chars).
constexpr uint16_t kMaxPayloadLen = 240;
// Largest frame, from '$' through the optional checksum digits, CR LF not counted.
constexpr uint16_t kMaxFrameLen = 256;

// Addresses and codes of protocol v1 (board-protocol.md sections 1 and 3).
constexpr char kHostAddress = 'P';   // PC / companion computer (the driver)
constexpr char kBoardAddress = 'C';  // the Cortex board

struct Frame {
  char dst = 0;
  char src = 0;
  char code = 0;
  uint16_t payload_len = 0;
  char payload[kMaxPayloadLen + 1] = {};  // always NUL-terminated
  bool had_checksum = false;              // the optional "*HH" was present (and matched)

  std::string_view payload_view() const { return std::string_view(payload, payload_len); }
};

}  // namespace imu_board
