// The name:value fields of D frames (board-protocol.md sections 2 and 4), parsed into a
// fixed-size table without heap allocation.
#pragma once

#include <cstdint>
#include <string_view>

namespace imu_board {

// Every known D-frame field, in the order of board-protocol.md section 4.
enum class FieldId : uint8_t {
  ts, n,
  ax, ay, az,
  gx, gy, gz,
  mx, my, mz,
  p, t,
  x, y, z,
  x_c, y_c, z_c,
  q1, q2, q3, q4,
  latG, lonG, altG,
  dop, hdop,
  altP,
  px, py, pz,
  vx, vy, vz,
  dx, dy, dz,
  kCount
};
constexpr int kFieldCount = static_cast<int>(FieldId::kCount);
static_assert(kFieldCount <= 64, "present/integral masks are 64 bits");

// Protocol name of a field ("ax", "latG", ...); "?" for an out-of-range id.
const char* fieldName(FieldId id);
// Field of a protocol name; false when the name is not a known field.
bool fieldFromName(std::string_view name, FieldId& id);

struct DataFields {
  uint64_t present = 0;   // bit i: field i was in the frame with a parsable value
  uint64_t integral = 0;  // bit i: that value was written as an integer (no '.', no exponent)
  double value[kFieldCount] = {};

  static constexpr uint64_t bit(FieldId id) { return uint64_t{1} << static_cast<int>(id); }
  bool has(FieldId id) const { return (present & bit(id)) != 0; }
  bool isIntegral(FieldId id) const { return (integral & bit(id)) != 0; }
  // Value of a field; 0 when absent (check has() first).
  double get(FieldId id) const { return value[static_cast<int>(id)]; }
  void clear() { present = 0; integral = 0; }
};

// Told about the parts of a payload that parseDataFields could not use.
class UnknownFieldSink {
 public:
  virtual ~UnknownFieldSink() = default;
  // A name that is not a known field (called for every occurrence; dedupe if needed).
  virtual void onUnknownField(std::string_view name) = 0;
  // A known field whose value did not parse (the field is dropped, the rest kept), or
  // a "pair" without ':' (then id is kCount and the whole text is in value).
  virtual void onBadValue(FieldId /*id*/, std::string_view /*text*/) {}
};

// Parses "name:value,name:value[,]" into fields (cleared first). Values are decimal
// integers or decimals with an optional exponent ("-12", "0.7071", "1.5e-3"); a value
// that does not parse, or is not finite, drops that field only. Unknown names are
// reported to sink (may be null) and ignored. A repeated field keeps its last value.
// Returns the number of fields stored.
int parseDataFields(std::string_view payload, DataFields& fields, UnknownFieldSink* sink);

}  // namespace imu_board
