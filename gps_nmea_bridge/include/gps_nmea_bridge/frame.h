// One NMEA frame ("$" up to the checksum): checksum verification and the split into
// comma-separated fields, as views into the caller's buffer (no allocation).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace gps_nmea {

enum class FrameStatus : uint8_t {
  kGoodChecksum,  // "*hh" present and right
  kNoChecksum,    // no '*' at all (NMEA makes the checksum optional for old receivers)
  kBadChecksum,   // '*' present, digits wrong, missing or not hex
  kTooShort,      // shorter than the shortest sentence ("$" + 5-char address + "*hh")
};

// Shortest possible sentence: "$GPXXX*hh".
constexpr std::size_t kMinFrameLength = 9;

// Verifies the frame and sets *payload to the text between '$' and '*' (or the end when
// there is no checksum). The checksum is the XOR of the payload bytes; the two hex
// digits after '*' may be upper or lower case. Bytes after those two digits are ignored:
// in real captures they are the tail of an earlier cut-off sentence, and the checksum
// already vouches for everything before the '*'.
FrameStatus check_frame(std::string_view frame, std::string_view* payload);

// The payload split at commas: fields[0] is the address ("GPGGA", "PSTI", ...).
struct Fields {
  static constexpr std::size_t kMax = 40;  // GSV with 4 satellites + signal id has 22
  std::array<std::string_view, kMax> field;
  std::size_t count = 0;
  bool overflow = false;  // more than kMax fields: the sentence is malformed

  std::string_view operator[](std::size_t i) const {
    return i < count ? field[i] : std::string_view();
  }
};

void split_fields(std::string_view payload, Fields* fields);

}  // namespace gps_nmea
