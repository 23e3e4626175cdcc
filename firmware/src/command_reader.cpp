#include "firmware/command_reader.h"

namespace firmware {
namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

const char* describeCommandError(CommandError e) {
  switch (e) {
    case CommandError::kNone: return "no error";
    case CommandError::kTooLong: return "bad command: frame longer than 256 bytes";
    case CommandError::kBadByte: return "bad command: byte outside 0x20..0x7E";
    case CommandError::kBadChecksum: return "bad command: checksum mismatch";
    case CommandError::kNotForBoard: return "bad command: not addressed to C from P";
    case CommandError::kUnknownCode: return "bad command: expected R1..R3, G<1..100000>, S0/S1";
    case CommandError::kBadArgument: return "bad command: argument out of range (R1..R3, G1..100000, S0/S1)";
  }
  return "bad command";
}

CommandReader::Event CommandReader::feed(char c, uint32_t now_us) {
  last_byte_us_ = now_us;
  // A '$' always starts a frame: a pending one without terminator ends here.
  if (c == '$') {
    Event e = in_frame_ ? finish() : Event::kNone;
    in_frame_ = true;
    len_ = 0;
    star_ = 0;
    buf_[len_++] = c;
    // (The event of the ended frame is reported; the new one continues.)
    return e;
  }
  if (!in_frame_) {
    if (c != '\r' && c != '\n') ++skipped_;
    return Event::kNone;
  }
  if (c == '\r' || c == '\n') return finish();
  if (c < 0x20 || c > 0x7E) {
    in_frame_ = false;
    return fail(CommandError::kBadByte);
  }
  if (len_ >= kMaxFrameLen) {
    in_frame_ = false;
    return fail(CommandError::kTooLong);
  }
  buf_[len_++] = c;
  if (c == '*') star_ = len_;
  return Event::kNone;
}

CommandReader::Event CommandReader::poll(uint32_t now_us) {
  if (!in_frame_ || now_us - last_byte_us_ < kQuietUs) return Event::kNone;
  return finish();
}

CommandReader::Event CommandReader::fail(CommandError e) {
  error_ = e;
  ++errors_;
  return Event::kError;
}

CommandReader::Event CommandReader::finish() {
  in_frame_ = false;
  // The frame ends at its last '*'; after it nothing or two hex digits (checksum).
  if (star_ == 0) return fail(CommandError::kUnknownCode);
  const size_t tail = len_ - star_;
  const size_t body_end = star_ - 1;  // index of the '*'
  if (tail != 0 && tail != 2) return fail(CommandError::kBadChecksum);
  if (body_end < 3) return fail(CommandError::kNotForBoard);
  if (tail == 2) {
    const int hi = hexValue(buf_[star_]), lo = hexValue(buf_[star_ + 1]);
    uint8_t sum = 0;
    for (size_t i = 1; i < body_end; ++i) sum ^= static_cast<uint8_t>(buf_[i]);
    if (hi < 0 || lo < 0 || sum != static_cast<uint8_t>(hi * 16 + lo)) return fail(CommandError::kBadChecksum);
  }
  if (buf_[1] != 'C' || buf_[2] != 'P') return fail(CommandError::kNotForBoard);
  return validate(buf_ + 3, body_end - 3);
}

CommandReader::Event CommandReader::validate(const char* body, size_t len) {
  // CODE and a decimal argument: R1..R3, G1..100000, S0/S1.
  if (len == 0) return fail(CommandError::kUnknownCode);
  const char code = body[0];
  if (code != 'R' && code != 'G' && code != 'S') return fail(CommandError::kUnknownCode);
  if (len == 1) return fail(CommandError::kBadArgument);
  uint32_t value = 0;
  for (size_t i = 1; i < len; ++i) {
    if (body[i] < '0' || body[i] > '9') return fail(CommandError::kBadArgument);
    if (value <= kMaxGather) value = value * 10 + static_cast<uint32_t>(body[i] - '0');
  }
  const bool ok = (code == 'R' && value >= 1 && value <= 3) || (code == 'G' && value >= 1 && value <= kMaxGather) ||
                  (code == 'S' && value <= 1);
  if (!ok) return fail(CommandError::kBadArgument);
  command_.code = code;
  command_.arg = value;
  ++commands_;
  return Event::kCommand;
}

}  // namespace firmware
