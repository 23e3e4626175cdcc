#include "gps_nmea_bridge/frame.h"

#include <cstring>

namespace gps_nmea {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

FrameStatus check_frame(std::string_view frame, std::string_view* payload) {
  *payload = std::string_view();
  if (frame.size() < kMinFrameLength || frame[0] != '$') return FrameStatus::kTooShort;
  const char* begin = frame.data() + 1;
  const char* end = frame.data() + frame.size();
  unsigned sum = 0;
  const char* p = begin;
  for (; p != end && *p != '*'; ++p) sum ^= static_cast<unsigned char>(*p);
  *payload = std::string_view(begin, static_cast<std::size_t>(p - begin));
  if (p == end) return FrameStatus::kNoChecksum;
  if (end - p < 3) return FrameStatus::kBadChecksum;
  const int high = hex_value(p[1]);
  const int low = hex_value(p[2]);
  if (high < 0 || low < 0) return FrameStatus::kBadChecksum;
  return static_cast<unsigned>(high * 16 + low) == sum ? FrameStatus::kGoodChecksum
                                                       : FrameStatus::kBadChecksum;
}

void split_fields(std::string_view payload, Fields* fields) {
  fields->count = 0;
  fields->overflow = false;
  const char* p = payload.data();
  const char* end = p + payload.size();
  while (true) {
    const void* found = std::memchr(p, ',', static_cast<std::size_t>(end - p));
    const char* comma = found ? static_cast<const char*>(found) : end;
    if (fields->count == Fields::kMax) {
      fields->overflow = true;
      return;
    }
    fields->field[fields->count++] = std::string_view(p, static_cast<std::size_t>(comma - p));
    if (comma == end) return;
    p = comma + 1;
  }
}

}  // namespace gps_nmea
