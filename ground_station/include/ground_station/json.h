// A small JSON writer and a bounded reader for the ground station's messages.
// Why hand-written: Debian 12's Boost 1.74 has no Boost.JSON, and the messages are
// small and flat. ROS-free.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace ground_station {

// Appends JSON text to a string. The caller writes keys and values in order; commas
// are inserted automatically. Strings are escaped and invalid UTF-8 is replaced by
// U+FFFD, so every output is valid UTF-8 (a browser closes a WebSocket on a text frame
// that is not). Non-finite numbers become null.
class JsonWriter {
 public:
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(std::string_view k);
  JsonWriter& string(std::string_view s);
  JsonWriter& boolean(bool b);
  JsonWriter& null();
  JsonWriter& integer(long long v);
  // fixed number of decimals, trailing zeros trimmed ("1.5", "2", "-0.25")
  JsonWriter& fixed(double v, int decimals);
  // significant digits (for values whose magnitude varies: tesla, counters)
  JsonWriter& general(double v, int significant = 6);
  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }
  void reserve(std::size_t n) { out_.reserve(n); }

 private:
  void separator();
  std::string out_;
  bool need_comma_ = false;
};

// Escapes s as a JSON string (with quotes) onto out; invalid UTF-8 -> U+FFFD.
void appendJsonString(std::string& out, std::string_view s);

// A flat JSON object as the clients send it: {"key": string|number|bool|null, ...}.
// Nested objects/arrays are refused (no client message needs them), so the parser has
// no recursion and its cost is linear in the (already bounded) input.
struct JsonValue {
  enum class Kind { kNull, kBool, kNumber, kString } kind = Kind::kNull;
  bool b = false;
  double number = 0.0;
  std::string text;
};
using FlatObject = std::map<std::string, JsonValue, std::less<>>;

// Parses text into *out. false with a reason in *error on anything but a flat object,
// on more than max_keys keys, duplicate keys or trailing garbage.
bool parseFlatObject(std::string_view text, FlatObject* out, std::string* error,
                     std::size_t max_keys = 16);

}  // namespace ground_station
