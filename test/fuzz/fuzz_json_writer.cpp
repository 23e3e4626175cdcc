// libFuzzer target: the ground station's JSON writer (every server -> client message is
// written with it, and a browser drops the WebSocket on a text frame that is not valid
// UTF-8 or a message it cannot parse). The input is a little program: each byte picks a
// call (begin/end object or array, a string of the next bytes, a boolean, null, an
// integer, a fixed or general number of the next 8 bytes as a double), so arbitrary
// bytes reach keys, strings and numbers in any nesting. Checks, besides the sanitizers:
// - the output is one valid JSON text (RFC 8259, checked by a strict parser here) and
//   valid UTF-8;
// - every string and key parses back to what was written when that was valid UTF-8
//   (invalid bytes become U+FFFD, never pass through);
// - integers and 17-digit general numbers parse back exactly; a non-finite number is null;
// - a flat object of the same values reads back through parseFlatObject (the reader the
//   server uses for client messages) to the same keys and values;
// and parseFlatObject on the raw bytes never fails without a reason.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "ground_station/json.h"

using namespace ground_station;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

// Valid UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
bool validUtf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    uint32_t cp = n == 1 ? c : c & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += n;
  }
  return true;
}

// A strict JSON parser that records the strings and numbers it reads, in order.
struct Strict {
  std::string_view s;
  std::size_t i = 0;
  std::vector<std::string> strings;
  std::vector<std::string> numbers;  // their text
  std::vector<bool> nulls;           // per scalar value: was it null

  bool at(char c) const { return i < s.size() && s[i] == c; }
  void ws() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) ++i;
  }
  bool literal(std::string_view w) {
    if (s.substr(i, w.size()) != w) return false;
    i += w.size();
    return true;
  }
  static int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }
  static void putUtf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) out.push_back(static_cast<char>(cp));
    else if (cp < 0x800) { out.push_back(static_cast<char>(0xC0 | (cp >> 6))); out.push_back(static_cast<char>(0x80 | (cp & 0x3F))); }
    else if (cp < 0x10000) { out.push_back(static_cast<char>(0xE0 | (cp >> 12))); out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F))); out.push_back(static_cast<char>(0x80 | (cp & 0x3F))); }
    else { out.push_back(static_cast<char>(0xF0 | (cp >> 18))); out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F))); out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F))); out.push_back(static_cast<char>(0x80 | (cp & 0x3F))); }
  }
  bool string(std::string* out) {
    if (!at('"')) return false;
    ++i;
    for (;;) {
      if (i >= s.size()) return false;
      const unsigned char c = static_cast<unsigned char>(s[i]);
      if (c == '"') { ++i; return true; }
      if (c < 0x20) return false;  // control characters must be escaped
      if (c != '\\') { out->push_back(static_cast<char>(c)); ++i; continue; }
      if (++i >= s.size()) return false;
      const char e = s[i++];
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          if (i + 4 > s.size()) return false;
          uint32_t cp = 0;
          for (int k = 0; k < 4; ++k) {
            const int h = hex(s[i + k]);
            if (h < 0) return false;
            cp = cp * 16 + static_cast<uint32_t>(h);
          }
          i += 4;
          if (cp >= 0xD800 && cp <= 0xDFFF) return false;  // the writer never splits into surrogates
          putUtf8(*out, cp);
          break;
        }
        default: return false;
      }
    }
  }
  bool number() {
    const std::size_t start = i;
    if (at('-')) ++i;
    if (at('0')) ++i;
    else if (i < s.size() && s[i] >= '1' && s[i] <= '9') while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    else return false;
    if (at('.')) {
      ++i;
      if (!(i < s.size() && s[i] >= '0' && s[i] <= '9')) return false;
      while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    }
    if (at('e') || at('E')) {
      ++i;
      if (at('+') || at('-')) ++i;
      if (!(i < s.size() && s[i] >= '0' && s[i] <= '9')) return false;
      while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    }
    numbers.emplace_back(s.substr(start, i - start));
    return true;
  }
  bool value(int depth) {
    if (depth > 200) return false;
    ws();
    if (at('{')) {
      ++i;
      ws();
      if (at('}')) { ++i; return true; }
      for (;;) {
        ws();
        std::string k;
        if (!string(&k)) return false;
        strings.push_back(std::move(k));
        ws();
        if (!at(':')) return false;
        ++i;
        if (!value(depth + 1)) return false;
        ws();
        if (at('}')) { ++i; return true; }
        if (!at(',')) return false;
        ++i;
      }
    }
    if (at('[')) {
      ++i;
      ws();
      if (at(']')) { ++i; return true; }
      for (;;) {
        if (!value(depth + 1)) return false;
        ws();
        if (at(']')) { ++i; return true; }
        if (!at(',')) return false;
        ++i;
      }
    }
    if (at('"')) {
      std::string v;
      if (!string(&v)) return false;
      strings.push_back(std::move(v));
      nulls.push_back(false);
      return true;
    }
    if (literal("true") || literal("false")) { nulls.push_back(false); return true; }
    if (literal("null")) { nulls.push_back(true); return true; }
    nulls.push_back(false);
    return number();
  }
  bool document() {
    if (!value(0)) return false;
    ws();
    return i == s.size();
  }
};

struct Input {
  const uint8_t* p;
  std::size_t n;
  bool empty() const { return n == 0; }
  uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::string bytes(std::size_t k) {
    k = std::min(k, n);
    std::string out(reinterpret_cast<const char*>(p), k);
    p += k;
    n -= k;
    return out;
  }
  uint64_t u64() {
    uint64_t v = 0;
    const std::string b = bytes(8);
    std::memcpy(&v, b.data(), b.size());
    return v;
  }
  double f64() {
    const uint64_t v = u64();
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
};

// What the program wrote, for the checks after parsing.
struct Expected {
  std::vector<std::string> strings;  // keys and string values, in order
  struct Number { bool is_null; bool exact; double value; long long integer; bool is_integer; };
  std::vector<Number> numbers;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in{data, size};
  JsonWriter w;
  Expected ex;
  std::vector<bool> stack;  // true: object (a key precedes every value)
  w.beginArray();
  stack.push_back(false);
  auto beforeValue = [&] {
    if (stack.back()) {
      std::string k = in.bytes(in.byte() % 24);
      w.key(k);
      ex.strings.push_back(std::move(k));
    }
  };
  while (!in.empty()) {
    const uint8_t op = in.byte();
    switch (op % 10) {
      case 0:
      case 1:
        if (stack.size() >= 64) break;
        beforeValue();
        if (op % 10 == 0) w.beginObject(); else w.beginArray();
        stack.push_back(op % 10 == 0);
        break;
      case 2:
        if (stack.size() == 1) break;
        if (stack.back()) w.endObject(); else w.endArray();
        stack.pop_back();
        break;
      case 3: {
        beforeValue();
        std::string v = in.bytes(in.byte());
        w.string(v);
        ex.strings.push_back(std::move(v));
        break;
      }
      case 4: beforeValue(); w.boolean(op & 0x80); break;
      case 5: beforeValue(); w.null(); break;
      case 6: {
        beforeValue();
        const long long v = static_cast<long long>(in.u64());
        w.integer(v);
        ex.numbers.push_back({false, true, 0.0, v, true});
        break;
      }
      case 7:
      case 8: {
        beforeValue();
        const double v = in.f64();
        const int digits = static_cast<int>(in.byte() % 24) - 2;  // out of range on purpose
        if (op % 10 == 7) w.fixed(v, digits); else w.general(v, digits);
        ex.numbers.push_back({!std::isfinite(v), op % 10 == 8 && digits >= 17, v, 0, false});
        break;
      }
      case 9: {  // a flat object of key/values as a client would send them
        const int n = in.byte() % 20;
        JsonWriter flat;
        flat.beginObject();
        std::vector<std::pair<std::string, std::string>> kv;
        for (int k = 0; k < n; ++k) {
          std::string key = std::to_string(k) + ":" + in.bytes(in.byte() % 8);  // unique: k before the first colon
          std::string value = in.bytes(in.byte() % 32);
          flat.key(key).string(value);
          kv.emplace_back(std::move(key), std::move(value));
        }
        flat.endObject();
        FlatObject obj;
        std::string error;
        const bool ok = parseFlatObject(flat.str(), &obj, &error);
        require(ok == (n <= 16));  // parseFlatObject's default max_keys
        if (!ok) { require(!error.empty()); break; }
        require(obj.size() == kv.size());
        for (const auto& [key, value] : kv) {
          if (!validUtf8(key) || !validUtf8(value)) continue;
          const auto it = obj.find(key);
          require(it != obj.end() && it->second.kind == JsonValue::Kind::kString && it->second.text == value);
        }
        break;
      }
    }
  }
  while (!stack.empty()) {
    if (stack.back()) w.endObject(); else w.endArray();
    stack.pop_back();
  }

  const std::string& out = w.str();
  require(validUtf8(out));
  Strict p;
  p.s = out;
  require(p.document());
  require(p.strings.size() == ex.strings.size());
  for (std::size_t k = 0; k < ex.strings.size(); ++k) {
    require(validUtf8(p.strings[k]));
    if (validUtf8(ex.strings[k])) require(p.strings[k] == ex.strings[k]);
    else require(p.strings[k].size() <= 3 * ex.strings[k].size());
  }
  // numbers: every non-null number written appears, in order
  std::size_t next = 0;
  for (const Expected::Number& e : ex.numbers) {
    if (e.is_null) continue;
    require(next < p.numbers.size());
    const std::string& text = p.numbers[next++];
    if (e.is_integer) require(std::strtoll(text.c_str(), nullptr, 10) == e.integer);
    else if (e.exact) require(std::strtod(text.c_str(), nullptr) == e.value);
    else require(std::isfinite(std::strtod(text.c_str(), nullptr)));
  }
  require(next == p.numbers.size());

  // the reader on the raw bytes: refusal with a reason, or a bounded flat object
  FlatObject obj;
  std::string error;
  if (!parseFlatObject(std::string_view(reinterpret_cast<const char*>(data), size), &obj, &error))
    require(!error.empty());
  else
    require(obj.size() <= 16);
  return 0;
}
