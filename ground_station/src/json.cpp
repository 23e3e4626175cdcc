#include "ground_station/json.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ground_station {

namespace {

// Length of the valid UTF-8 sequence starting at s[i], 0 when invalid (overlong forms,
// surrogates and code points above U+10FFFF are invalid too).
std::size_t utf8Length(std::string_view s, std::size_t i) {
  const auto c0 = static_cast<unsigned char>(s[i]);
  if (c0 < 0x80) return 1;
  std::size_t n;
  uint32_t cp;
  if ((c0 & 0xE0) == 0xC0) { n = 2; cp = c0 & 0x1F; }
  else if ((c0 & 0xF0) == 0xE0) { n = 3; cp = c0 & 0x0F; }
  else if ((c0 & 0xF8) == 0xF0) { n = 4; cp = c0 & 0x07; }
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto c = static_cast<unsigned char>(s[i + k]);
    if ((c & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (c & 0x3F);
  }
  if ((n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000)) return 0;
  if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

// Rounding near the largest double can print a number a reader takes for infinity
// ("%.1g" of 1.7e308 is "2e+308"): print all 17 digits then, which read back exactly.
void keepFinite(char* buf, std::size_t size, double v) {
  if (!std::isfinite(std::strtod(buf, nullptr))) std::snprintf(buf, size, "%.17g", v);
}

}  // namespace

void appendJsonString(std::string& out, std::string_view s) {
  out.push_back('"');
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8Length(s, i);
      if (n == 0) {
        out += "\xEF\xBF\xBD";  // U+FFFD
        ++i;
      } else {
        out.append(s.data() + i, n);
        i += n;
      }
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out.push_back(static_cast<char>(c));
        }
    }
    ++i;
  }
  out.push_back('"');
}

void JsonWriter::separator() {
  if (need_comma_) out_.push_back(',');
  need_comma_ = true;
}

JsonWriter& JsonWriter::beginObject() { separator(); out_.push_back('{'); need_comma_ = false; return *this; }
JsonWriter& JsonWriter::endObject() { out_.push_back('}'); need_comma_ = true; return *this; }
JsonWriter& JsonWriter::beginArray() { separator(); out_.push_back('['); need_comma_ = false; return *this; }
JsonWriter& JsonWriter::endArray() { out_.push_back(']'); need_comma_ = true; return *this; }

JsonWriter& JsonWriter::key(std::string_view k) {
  separator();
  appendJsonString(out_, k);
  out_.push_back(':');
  need_comma_ = false;  // the value follows without a comma
  return *this;
}

JsonWriter& JsonWriter::string(std::string_view s) { separator(); appendJsonString(out_, s); return *this; }
JsonWriter& JsonWriter::boolean(bool b) { separator(); out_ += b ? "true" : "false"; return *this; }
JsonWriter& JsonWriter::null() { separator(); out_ += "null"; return *this; }

JsonWriter& JsonWriter::integer(long long v) {
  separator();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld", v);
  out_ += buf;
  return *this;
}

JsonWriter& JsonWriter::fixed(double v, int decimals) {
  if (!std::isfinite(v)) return null();
  separator();
  char buf[64];
  if (decimals < 0) decimals = 0;
  if (decimals > 12) decimals = 12;
  int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  if (n <= 0 || n >= static_cast<int>(sizeof buf)) {  // huge magnitude: fall back
    n = std::snprintf(buf, sizeof buf, "%.6g", v);
    keepFinite(buf, sizeof buf, v);
  } else if (std::memchr(buf, '.', static_cast<std::size_t>(n))) {
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
    buf[n] = '\0';
  }
  if (std::strcmp(buf, "-0") == 0) std::strcpy(buf, "0");
  out_ += buf;
  return *this;
}

JsonWriter& JsonWriter::general(double v, int significant) {
  if (!std::isfinite(v)) return null();
  separator();
  char buf[64];
  if (significant < 1) significant = 1;
  if (significant > 17) significant = 17;
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  keepFinite(buf, sizeof buf, v);
  out_ += buf;
  return *this;
}

// ---------------------------------------------------------------- reader

namespace {

struct Cursor {
  std::string_view s;
  std::size_t i = 0;
  void skipWs() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) ++i;
  }
  bool eat(char c) {
    skipWs();
    if (i < s.size() && s[i] == c) { ++i; return true; }
    return false;
  }
};

void appendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

bool parseHex4(Cursor& c, uint32_t* v) {
  if (c.i + 4 > c.s.size()) return false;
  uint32_t r = 0;
  for (int k = 0; k < 4; ++k) {
    const char h = c.s[c.i++];
    r <<= 4;
    if (h >= '0' && h <= '9') r |= static_cast<uint32_t>(h - '0');
    else if (h >= 'a' && h <= 'f') r |= static_cast<uint32_t>(h - 'a' + 10);
    else if (h >= 'A' && h <= 'F') r |= static_cast<uint32_t>(h - 'A' + 10);
    else return false;
  }
  *v = r;
  return true;
}

bool parseString(Cursor& c, std::string* out, std::string* error) {
  if (!c.eat('"')) { *error = "expected a string"; return false; }
  out->clear();
  while (c.i < c.s.size()) {
    const auto ch = static_cast<unsigned char>(c.s[c.i]);
    if (ch == '"') { ++c.i; return true; }
    if (ch < 0x20) { *error = "control character in a string"; return false; }
    if (ch == '\\') {
      if (++c.i >= c.s.size()) break;
      const char e = c.s[c.i++];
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
          uint32_t cp;
          if (!parseHex4(c, &cp)) { *error = "bad \\u escape"; return false; }
          if (cp >= 0xD800 && cp <= 0xDBFF) {  // surrogate pair
            uint32_t lo;
            if (c.i + 2 > c.s.size() || c.s[c.i] != '\\' || c.s[c.i + 1] != 'u') { *error = "lone surrogate"; return false; }
            c.i += 2;
            if (!parseHex4(c, &lo) || lo < 0xDC00 || lo > 0xDFFF) { *error = "lone surrogate"; return false; }
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            *error = "lone surrogate";
            return false;
          }
          appendUtf8(*out, cp);
          break;
        }
        default: *error = "bad escape"; return false;
      }
      continue;
    }
    out->push_back(static_cast<char>(ch));
    ++c.i;
  }
  *error = "unterminated string";
  return false;
}

bool parseNumber(Cursor& c, double* v, std::string* error) {
  // JSON grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
  const std::size_t start = c.i;
  auto digit = [&](std::size_t k) { return k < c.s.size() && c.s[k] >= '0' && c.s[k] <= '9'; };
  std::size_t k = c.i;
  if (k < c.s.size() && c.s[k] == '-') ++k;
  if (!digit(k)) { *error = "bad number"; return false; }
  if (c.s[k] == '0') ++k; else while (digit(k)) ++k;
  if (k < c.s.size() && c.s[k] == '.') {
    ++k;
    if (!digit(k)) { *error = "bad number"; return false; }
    while (digit(k)) ++k;
  }
  if (k < c.s.size() && (c.s[k] == 'e' || c.s[k] == 'E')) {
    ++k;
    if (k < c.s.size() && (c.s[k] == '+' || c.s[k] == '-')) ++k;
    if (!digit(k)) { *error = "bad number"; return false; }
    while (digit(k)) ++k;
  }
  if (k - start > 64) { *error = "number too long"; return false; }
  const std::string tmp(c.s.substr(start, k - start));
  *v = std::strtod(tmp.c_str(), nullptr);
  c.i = k;
  return true;
}

bool literal(Cursor& c, std::string_view word) {
  if (c.s.substr(c.i, word.size()) == word) { c.i += word.size(); return true; }
  return false;
}

}  // namespace

bool parseFlatObject(std::string_view text, FlatObject* out, std::string* error, std::size_t max_keys) {
  out->clear();
  Cursor c{text};
  if (!c.eat('{')) { *error = "not a JSON object"; return false; }
  if (!c.eat('}')) {
    for (;;) {
      std::string k;
      c.skipWs();
      if (!parseString(c, &k, error)) return false;
      if (!c.eat(':')) { *error = "expected ':'"; return false; }
      c.skipWs();
      JsonValue v;
      if (c.i >= c.s.size()) { *error = "missing value"; return false; }
      const char ch = c.s[c.i];
      if (ch == '"') {
        v.kind = JsonValue::Kind::kString;
        if (!parseString(c, &v.text, error)) return false;
      } else if (ch == '-' || (ch >= '0' && ch <= '9')) {
        v.kind = JsonValue::Kind::kNumber;
        if (!parseNumber(c, &v.number, error)) return false;
      } else if (literal(c, "true")) {
        v.kind = JsonValue::Kind::kBool; v.b = true;
      } else if (literal(c, "false")) {
        v.kind = JsonValue::Kind::kBool; v.b = false;
      } else if (literal(c, "null")) {
        v.kind = JsonValue::Kind::kNull;
      } else if (ch == '{' || ch == '[') {
        *error = "nested values are not accepted";
        return false;
      } else {
        *error = "bad value";
        return false;
      }
      if (out->count(k)) { *error = "duplicate key"; return false; }
      if (out->size() >= max_keys) { *error = "too many keys"; return false; }
      out->emplace(std::move(k), std::move(v));
      if (c.eat(',')) continue;
      if (c.eat('}')) break;
      *error = "expected ',' or '}'";
      return false;
    }
  }
  c.skipWs();
  if (c.i != c.s.size()) { *error = "trailing characters"; return false; }
  return true;
}

}  // namespace ground_station
