// Validation of hand-typed commands for the board (see command_parser.h).
#include "imu_board_driver/command_parser.h"

#include "imu_board_driver/frame_encoder.h"

namespace imu_board {
namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const size_t first = s.find_first_not_of(ws);
  if (first == std::string_view::npos) return {};
  const size_t last = s.find_last_not_of(ws);
  return s.substr(first, last - first + 1);
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

// "R1", "G600", "S0": the code and its argument.
bool parseBody(std::string_view body, Command& command, std::string& error) {
  if (body.empty()) {
    error = "empty command: expected R1, R2, R3, G<1..100000>, S0 or S1";
    return false;
  }
  const char code = body[0];
  const std::string_view arg = body.substr(1);
  if (code != 'R' && code != 'G' && code != 'S') {
    error = "unknown command code '" + std::string(1, code) +
            "': expected R (request), G (gather) or S (streaming)";
    return false;
  }
  if (arg.empty()) {
    error = std::string("command ") + code + " needs an argument";
    return false;
  }
  uint64_t value = 0;
  for (const char c : arg) {
    if (c < '0' || c > '9') {
      error = "argument " + quoted(arg) + " of " + code + " is not a decimal number";
      return false;
    }
    if (value <= kMaxGatherCount) value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  if (code == 'R' && (value < 1 || value > 3)) {
    error = "R takes 1 (raw), 2 (quaternion) or 3 (Euler), not " + std::string(arg);
    return false;
  }
  if (code == 'G' && (value < 1 || value > kMaxGatherCount)) {
    error = "G takes a sample count 1.." + std::to_string(kMaxGatherCount) + ", not " +
            std::string(arg);
    return false;
  }
  if (code == 'S' && value > 1) {
    error = "S takes 1 (start) or 0 (stop), not " + std::string(arg);
    return false;
  }
  command.code = code;
  command.arg = static_cast<uint32_t>(value);
  return true;
}

}  // namespace

bool parseCommand(std::string_view text, Command& command, std::string& error) {
  const std::string_view s = trim(text);
  if (s.empty() || s[0] != '$') return parseBody(s, command, error);

  // A whole frame: $ C P <code><arg> * [HH]
  const size_t star = s.rfind('*');
  if (star == std::string_view::npos) {
    error = "frame " + quoted(s) + " has no closing '*'";
    return false;
  }
  const std::string_view checksum = s.substr(star + 1);
  const std::string_view inner = s.substr(1, star - 1);  // DST SRC CODE payload
  if (inner.size() < 3) {
    error = "frame " + quoted(s) + " is too short: expected $CP<code><argument>*";
    return false;
  }
  if (inner[0] != 'C' || inner[1] != 'P') {
    error = "frame " + quoted(s) + " must go to the board from the PC: it must start with $CP";
    return false;
  }
  if (!checksum.empty()) {
    if (checksum.size() != 2 || hexValue(checksum[0]) < 0 || hexValue(checksum[1]) < 0) {
      error = "checksum " + quoted(checksum) + " after '*' must be two hex digits";
      return false;
    }
    const int given = hexValue(checksum[0]) * 16 + hexValue(checksum[1]);
    const int actual = frameChecksum(inner.data(), inner.size());
    if (given != actual) {
      static const char hex[] = "0123456789ABCDEF";
      error = "checksum mismatch: frame says " + std::string(checksum) + ", content gives " +
              hex[actual >> 4] + hex[actual & 15];
      return false;
    }
  }
  return parseBody(inner.substr(2), command, error);
}

size_t encodeCommand(const Command& command, char* out, size_t cap, bool with_checksum,
                     bool with_crlf) {
  switch (command.code) {
    case 'R': return encodeRequest(out, cap, static_cast<int>(command.arg), with_checksum, with_crlf);
    case 'G': return encodeGather(out, cap, command.arg, with_checksum, with_crlf);
    case 'S':
      if (command.arg > 1) return 0;
      return encodeStreaming(out, cap, command.arg == 1, with_checksum, with_crlf);
    default: return 0;
  }
}

}  // namespace imu_board
