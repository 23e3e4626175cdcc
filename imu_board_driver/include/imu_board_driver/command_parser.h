// Host-side validation of a command typed by hand (the driver's ~send_frame service),
// kept out of frame_encoder.h because it uses std::string for its error message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace imu_board {

struct Command {
  char code = 0;      // 'R', 'G' or 'S'
  uint32_t arg = 0;   // R: 1..3, G: 1..100000, S: 0/1
};

// Accepts either a whole frame to the board, "$CPR1*" / "$CPG600*3A" (checksum optional,
// verified when present, trailing CR/LF/spaces ignored), or just the code and argument
// ("R1", "G600", "S0"). Only R1/R2/R3, G<1..100000>, S0/S1 are accepted; otherwise
// returns false with a message saying what is wrong.
bool parseCommand(std::string_view text, Command& command, std::string& error);

// Encodes a validated command as a frame to the board (0 on overflow).
size_t encodeCommand(const Command& command, char* out, size_t cap, bool with_checksum = false,
                     bool with_crlf = false);

}  // namespace imu_board
