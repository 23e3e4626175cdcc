// The board's side of the command frames (board-protocol.md sections 1 and 3):
// "$CPR1*", "$CPG600*3A\r\n", ... arrive byte by byte on USART1. Frames are delimited
// as the protocol says (CR/LF, a following '$', or a quiet line after the final '*'
// or its checksum), checked (DST 'C', SRC 'P', printable bytes, at most 256 bytes,
// the optional checksum) and validated like imu_board::parseCommand on the host:
// only R1/R2/R3, G<1..100000>, S0/S1. PORTABLE (no heap, no std::string): the host's
// parser keeps a std::string message, so the firmware has this one, and a host test
// holds the two to the same verdicts.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace firmware {

struct BoardCommand {
  char code = 0;     // 'R', 'G' or 'S'
  uint32_t arg = 0;
};

enum class CommandError : uint8_t {
  kNone = 0,
  kTooLong,
  kBadByte,
  kBadChecksum,
  kNotForBoard,   // DST is not 'C' or SRC is not 'P'
  kUnknownCode,
  kBadArgument,
};

// Text of an E frame for an error ("bad command: ...").
const char* describeCommandError(CommandError e);

constexpr uint32_t kMaxGather = 100000;

class CommandReader {
 public:
  static constexpr size_t kMaxFrameLen = 256;
  static constexpr uint32_t kQuietUs = 2000;  // a frame without CR/LF ends after this silence

  enum class Event : uint8_t { kNone, kCommand, kError };

  // One received byte at now_us.
  Event feed(char byte, uint32_t now_us);
  // Ends a pending frame once the line was quiet for kQuietUs (call every loop).
  Event poll(uint32_t now_us);

  const BoardCommand& command() const { return command_; }
  CommandError error() const { return error_; }
  uint32_t commands() const { return commands_; }
  uint32_t errors() const { return errors_; }
  uint32_t skippedBytes() const { return skipped_; }

 private:
  Event finish();
  Event fail(CommandError e);
  Event validate(const char* body, size_t len);

  char buf_[kMaxFrameLen + 1];
  size_t len_ = 0;
  bool in_frame_ = false;
  size_t star_ = 0;  // index of the last '*' + 1, 0 if none
  uint32_t last_byte_us_ = 0;
  BoardCommand command_;
  CommandError error_ = CommandError::kNone;
  uint32_t commands_ = 0, errors_ = 0, skipped_ = 0;
};

}  // namespace firmware
