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

// Parses a value that is not a plain integer (decimals, exponents) or rejects it.
// from_chars refuses a leading '+', so the sign is taken off first.
inline bool parseDecimal(const char* p, const char* end, double& value) {
  if (p == end) return false;
  bool negative = false;
  if (*p == '-' || *p == '+') {
    negative = (*p == '-');
    ++p;
  }
  if (p == end || *p == '-' || *p == '+') return false;
  double v = 0;
  const auto result = std::from_chars(p, end, v, std::chars_format::general);
  // isfinite rejects "inf", "nan" and overflow to infinity.
  if (result.ec != std::errc() || result.ptr != end || !std::isfinite(v)) return false;
  value = negative ? -v : v;
  return true;
}

inline void store(DataFields& fields, FieldId id, double v, bool integral, int& stored) {
  const uint64_t bit = DataFields::bit(id);
  if (!(fields.present & bit)) ++stored;
  fields.present |= bit;
  if (integral) fields.integral |= bit; else fields.integral &= ~bit;
  fields.value[static_cast<int>(id)] = v;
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
  // One pass: name up to ':', then a plain integer is parsed on the fly (raw counts,
  // the common case); anything else goes to from_chars up to the next ','.
  while (p < end) {
    const char* const name = p;
    while (p < end && *p != ':' && *p != ',') ++p;
    if (p == end || *p == ',') {  // no ':' in this pair; empty pairs are ignored
      if (p != name && sink) sink->onBadValue(FieldId::kCount, std::string_view(name, static_cast<size_t>(p - name)));
      if (p < end) ++p;
      continue;
    }
    const std::string_view name_view(name, static_cast<size_t>(p - name));
    ++p;  // ':'
    const char* const value = p;
    bool negative = false;
    if (p < end && (*p == '-' || *p == '+')) {
      negative = (*p == '-');
      ++p;
    }
    const char* const digits = p;
    int64_t v = 0;
    while (p < end && static_cast<unsigned>(*p - '0') <= 9) {
      // Only the first 16 digits are accumulated: longer runs are not plain integers
      // (from_chars takes them below) and would overflow int64_t (UB) from digit 19.
      if (p - digits < 16) v = v * 10 + (*p - '0');
      ++p;
    }
    const bool plain_integer = (p == end || *p == ',') && p != digits && p - digits <= 15;
    if (!plain_integer) {
      const void* comma = std::memchr(p, ',', static_cast<size_t>(end - p));
      p = comma ? static_cast<const char*>(comma) : end;
    }
    const char* const value_end = p;
    if (p < end) ++p;  // ','

    FieldId id;
    if (!lookup(name_view, id)) {
      if (sink) sink->onUnknownField(name_view);
      continue;
    }
    if (plain_integer) {
      store(fields, id, static_cast<double>(negative ? -v : v), true, stored);
      continue;
    }
    double d;
    if (parseDecimal(value, value_end, d)) {
      store(fields, id, d, false, stored);
    } else if (sink) {
      sink->onBadValue(id, std::string_view(value, static_cast<size_t>(value_end - value)));
    }
  }
  return stored;
}

}  // namespace imu_board
