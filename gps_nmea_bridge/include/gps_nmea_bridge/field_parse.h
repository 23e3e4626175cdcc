// Parsers for single NMEA fields. Each returns false when the field holds something
// that is not a value of its kind (the sentence is then malformed and dropped); an empty
// field is valid and leaves the optional empty: "the receiver did not say", never zero.
// Locale-free (std::from_chars), no allocation.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

namespace gps_nmea {

inline bool parse_double(std::string_view s, std::optional<double>* out) {
  out->reset();
  if (s.empty()) return true;
  double value = 0.0;
  const char* end = s.data() + s.size();
  const auto result = std::from_chars(s.data(), end, value, std::chars_format::fixed);
  if (result.ec != std::errc() || result.ptr != end || !std::isfinite(value)) return false;
  *out = value;
  return true;
}

inline bool parse_int(std::string_view s, std::optional<int>* out) {
  out->reset();
  if (s.empty()) return true;
  int value = 0;
  const char* end = s.data() + s.size();
  const auto result = std::from_chars(s.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return false;
  *out = value;
  return true;
}

// A single-character field ("A", "N", ...); '\0' when empty.
inline bool parse_char(std::string_view s, char* out) {
  *out = '\0';
  if (s.size() > 1) return false;
  if (s.size() == 1) *out = s[0];
  return true;
}

// Latitude "ddmm.mmmm" + hemisphere "N"/"S" (or longitude "dddmm.mmmm" + "E"/"W") to
// signed degrees. Both fields empty: absent. One without the other, minutes >= 60 or
// degrees out of range: malformed.
bool parse_angle(std::string_view value, std::string_view hemisphere, bool is_latitude,
                 std::optional<double>* out_deg);

// UTC time of day "hhmmss" or "hhmmss.sss" to seconds since midnight.
bool parse_time_of_day(std::string_view s, std::optional<double>* out_s);

struct Date {
  int year = 0;   // four digits
  int month = 0;  // 1..12
  int day = 0;    // 1..31
};

// RMC date "ddmmyy"; two-digit years below 80 are 20yy, others 19yy (NMEA has no
// century; 1980 is the start of GPS time).
bool parse_ddmmyy(std::string_view s, std::optional<Date>* out);

// Time of day in whole milliseconds, the key that tells epochs apart.
inline int64_t time_key_ms(double seconds_of_day) {
  return static_cast<int64_t>(std::llround(seconds_of_day * 1000.0));
}

}  // namespace gps_nmea
