// Parsing of D-frame "name:value," payloads without heap allocation.
#include "imu_board_driver/data_fields.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace imu_board {
namespace {

const char* const kNames[kFieldCount] = {
    "ts",   "n",    "ax",   "ay",  "az",   "gx",   "gy", "gz", "mx", "my",
    "mz",   "p",    "t",    "x",   "y",    "z",    "x_c", "y_c", "z_c", "q1",
    "q2",   "q3",   "q4",   "latG", "lonG", "altG", "dop", "hdop", "altP", "px",
    "py",   "pz",   "vx",   "vy",  "vz",   "dx",   "dy", "dz"};

// Names are at most 4 bytes and never contain NUL, so packing them into a uint32
// gives a unique key for a switch (the compiler turns it into a binary search).
constexpr uint32_t pack(const char* s, size_t n) {
  uint32_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(s[i])) << (8 * i);
  return v;
}
constexpr uint32_t pack(const char* s) { return pack(s, std::char_traits<char>::length(s)); }

inline bool lookup(std::string_view name, FieldId& id) {
  if (name.empty() || name.size() > 4) return false;
  int i = -1;
  switch (pack(name.data(), name.size())) {
#define IMU_BOARD_FIELD(f) \
  case pack(#f): i = static_cast<int>(FieldId::f); break;
    IMU_BOARD_FIELD(ts) IMU_BOARD_FIELD(n)
    IMU_BOARD_FIELD(ax) IMU_BOARD_FIELD(ay) IMU_BOARD_FIELD(az)
    IMU_BOARD_FIELD(gx) IMU_BOARD_FIELD(gy) IMU_BOARD_FIELD(gz)
    IMU_BOARD_FIELD(mx) IMU_BOARD_FIELD(my) IMU_BOARD_FIELD(mz)
    IMU_BOARD_FIELD(p) IMU_BOARD_FIELD(t)
    IMU_BOARD_FIELD(x) IMU_BOARD_FIELD(y) IMU_BOARD_FIELD(z)
    IMU_BOARD_FIELD(x_c) IMU_BOARD_FIELD(y_c) IMU_BOARD_FIELD(z_c)
    IMU_BOARD_FIELD(q1) IMU_BOARD_FIELD(q2) IMU_BOARD_FIELD(q3) IMU_BOARD_FIELD(q4)
    IMU_BOARD_FIELD(latG) IMU_BOARD_FIELD(lonG) IMU_BOARD_FIELD(altG)
    IMU_BOARD_FIELD(dop) IMU_BOARD_FIELD(hdop) IMU_BOARD_FIELD(altP)
    IMU_BOARD_FIELD(px) IMU_BOARD_FIELD(py) IMU_BOARD_FIELD(pz)
    IMU_BOARD_FIELD(vx) IMU_BOARD_FIELD(vy) IMU_BOARD_FIELD(vz)
    IMU_BOARD_FIELD(dx) IMU_BOARD_FIELD(dy) IMU_BOARD_FIELD(dz)
#undef IMU_BOARD_FIELD
    default: return false;
  }
  id = static_cast<FieldId>(i);
  return true;
}

// Parses a whole value. Plain integers (the common case: raw counts) take a fast
// path; anything with '.', or an exponent goes through std::from_chars.
inline bool parseValue(std::string_view text, double& value, bool& integral) {
  const char* p = text.data();
  const char* end = p + text.size();
  if (p == end) return false;
  bool negative = false;
  const char* q = p;
  if (*q == '-' || *q == '+') {
    negative = (*q == '-');
    ++q;
  }
  if (q == end) return false;
  if (end - q <= 15) {  // up to 15 digits: exact in int64 and in double
    int64_t v = 0;
    const char* r = q;
    while (r != end && static_cast<unsigned>(*r - '0') <= 9) {
      v = v * 10 + (*r - '0');
      ++r;
    }
    if (r == end) {
      value = static_cast<double>(negative ? -v : v);
      integral = true;
      return true;
    }
  }
  // from_chars refuses a leading '+'; a sign was already consumed into q.
  double v = 0;
  auto result = std::from_chars(q, end, v, std::chars_format::general);
  if (result.ec != std::errc() || result.ptr != end || !std::isfinite(v)) return false;
  // from_chars accepts "inf"/"nan" spellings; isfinite rejected those. A digit must be
  // present (from_chars also guarantees that for general format).
  value = negative ? -v : v;
  integral = false;
  return true;
}

}  // namespace

const char* fieldName(FieldId id) {
  const int i = static_cast<int>(id);
  return (i >= 0 && i < kFieldCount) ? kNames[i] : "?";
}

bool fieldFromName(std::string_view name, FieldId& id) { return lookup(name, id); }

int parseDataFields(std::string_view payload, DataFields& fields, UnknownFieldSink* sink) {
  fields.clear();
  int stored = 0;
  const char* p = payload.data();
  const char* const end = p + payload.size();
  while (p < end) {
    const char* comma = static_cast<const char*>(std::memchr(p, ',', static_cast<size_t>(end - p)));
    const char* pair_end = comma ? comma : end;
    if (pair_end != p) {  // empty pairs (",,", trailing comma) are ignored
      const std::string_view pair(p, static_cast<size_t>(pair_end - p));
      const size_t colon = pair.find(':');
      if (colon == std::string_view::npos) {
        if (sink) sink->onBadValue(FieldId::kCount, pair);
      } else {
        const std::string_view name = pair.substr(0, colon);
        const std::string_view text = pair.substr(colon + 1);
        FieldId id;
        if (!lookup(name, id)) {
          if (sink) sink->onUnknownField(name);
        } else {
          double v;
          bool integral;
          if (parseValue(text, v, integral)) {
            const int i = static_cast<int>(id);
            const uint64_t bit = DataFields::bit(id);
            if (!(fields.present & bit)) ++stored;
            fields.present |= bit;
            if (integral) fields.integral |= bit; else fields.integral &= ~bit;
            fields.value[i] = v;
          } else if (sink) {
            sink->onBadValue(id, text);
          }
        }
      }
    }
    if (!comma) break;
    p = comma + 1;
  }
  return stored;
}

}  // namespace imu_board
