// Portable frame encoder: no heap, no exceptions, no printf (see frame_encoder.h).
#include "imu_board_driver/frame_encoder.h"

namespace imu_board {
namespace {

const char kHex[] = "0123456789ABCDEF";
constexpr size_t kMaxPayload = 240;
constexpr char kHost = 'P';
constexpr char kBoard = 'C';

inline bool printable(char c) {
  return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) <= 0x7E;
}

// Decimal digits of v into tmp (reversed), returns the count.
inline int reversedDigits(uint64_t v, char* tmp) {
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  return n;
}

size_t encodeDecimalCommand(char* out, size_t cap, char code, uint32_t value, bool with_checksum,
                            bool with_crlf) {
  char tmp[12];
  char payload[12];
  const int n = reversedDigits(value, tmp);
  for (int i = 0; i < n; ++i) payload[i] = tmp[n - 1 - i];
  return encodeFrame(out, cap, kBoard, kHost, code, payload, static_cast<size_t>(n), with_checksum,
                     with_crlf);
}

}  // namespace

uint8_t frameChecksum(const char* data, size_t len) {
  uint8_t sum = 0;
  for (size_t i = 0; i < len; ++i) sum ^= static_cast<uint8_t>(data[i]);
  return sum;
}

size_t encodeFrame(char* out, size_t cap, char dst, char src, char code, const char* payload,
                   size_t len, bool with_checksum, bool with_crlf) {
  if (len > kMaxPayload || (len > 0 && payload == nullptr) || out == nullptr) return 0;
  if (!printable(dst) || !printable(src) || !printable(code)) return 0;
  const size_t total = 1 + 3 + len + 1 + (with_checksum ? 2 : 0) + (with_crlf ? 2 : 0);
  if (total > cap) return 0;
  size_t pos = 0;
  out[pos++] = '$';
  out[pos++] = dst;
  out[pos++] = src;
  out[pos++] = code;
  for (size_t i = 0; i < len; ++i) {
    if (!printable(payload[i])) return 0;
    out[pos++] = payload[i];
  }
  if (with_checksum) {
    const uint8_t sum = frameChecksum(out + 1, pos - 1);
    out[pos++] = '*';
    out[pos++] = kHex[sum >> 4];
    out[pos++] = kHex[sum & 0x0F];
  } else {
    out[pos++] = '*';
  }
  if (with_crlf) {
    out[pos++] = '\r';
    out[pos++] = '\n';
  }
  if (pos < cap) out[pos] = '\0';
  return pos;
}

bool DataFrameWriter::appendChar(char c, size_t& pos) {
  if (pos >= kCapacity) return false;
  buf_[pos++] = c;
  return true;
}

bool DataFrameWriter::appendName(const char* name, size_t& pos) {
  if (name == nullptr || *name == '\0') return false;
  for (const char* p = name; *p != '\0'; ++p) {
    if (!printable(*p) || *p == ',' || *p == ':' || *p == '$' || *p == '*') return false;
    if (!appendChar(*p, pos)) return false;
  }
  return appendChar(':', pos);
}

bool DataFrameWriter::appendUnsigned(uint64_t v, int min_digits, size_t& pos) {
  char tmp[24];
  int n = reversedDigits(v, tmp);
  while (n < min_digits) tmp[n++] = '0';
  for (int i = n - 1; i >= 0; --i) {
    if (!appendChar(tmp[i], pos)) return false;
  }
  return true;
}

bool DataFrameWriter::addInt(const char* name, int64_t value) {
  if (!ok_) return false;
  size_t pos = len_;
  const uint64_t magnitude =
      value < 0 ? static_cast<uint64_t>(-(value + 1)) + 1 : static_cast<uint64_t>(value);
  const bool fits = appendName(name, pos) && (value >= 0 || appendChar('-', pos)) &&
                    appendUnsigned(magnitude, 1, pos) && appendChar(',', pos);
  if (!fits) {
    ok_ = false;
    buf_[len_] = '\0';
    return false;
  }
  len_ = pos;
  buf_[len_] = '\0';
  return true;
}

bool DataFrameWriter::addFloat(const char* name, double value, int decimals) {
  if (!ok_) return false;
  // Finite check without <cmath> (value - value is NaN for inf and NaN).
  const bool finite = (value - value) == 0.0;
  if (!finite || decimals < 0 || decimals > 9) {
    ok_ = false;
    return false;
  }
  uint64_t pow10 = 1;
  for (int i = 0; i < decimals; ++i) pow10 *= 10;
  const bool negative = value < 0;
  const double scaled = (negative ? -value : value) * static_cast<double>(pow10) + 0.5;
  if (scaled >= 9.2e18) {
    ok_ = false;
    return false;
  }
  const uint64_t units = static_cast<uint64_t>(scaled);
  size_t pos = len_;
  bool fits = appendName(name, pos);
  if (fits && negative && units != 0) fits = appendChar('-', pos);  // no "-0.00"
  if (fits) fits = appendUnsigned(units / pow10, 1, pos);
  if (fits && decimals > 0) {
    fits = appendChar('.', pos) && appendUnsigned(units % pow10, decimals, pos);
  }
  if (fits) fits = appendChar(',', pos);
  if (!fits) {
    ok_ = false;
    buf_[len_] = '\0';
    return false;
  }
  len_ = pos;
  buf_[len_] = '\0';
  return true;
}

size_t DataFrameWriter::encode(char* out, size_t cap, char dst, char src, bool with_checksum,
                               bool with_crlf) const {
  if (!ok_) return 0;
  return encodeFrame(out, cap, dst, src, 'D', buf_, len_, with_checksum, with_crlf);
}

size_t encodeRequest(char* out, size_t cap, int kind, bool with_checksum, bool with_crlf) {
  if (kind < 1 || kind > 3) return 0;
  return encodeDecimalCommand(out, cap, 'R', static_cast<uint32_t>(kind), with_checksum, with_crlf);
}

size_t encodeGather(char* out, size_t cap, uint32_t count, bool with_checksum, bool with_crlf) {
  if (count < 1 || count > kMaxGatherCount) return 0;
  return encodeDecimalCommand(out, cap, 'G', count, with_checksum, with_crlf);
}

size_t encodeStreaming(char* out, size_t cap, bool on, bool with_checksum, bool with_crlf) {
  return encodeDecimalCommand(out, cap, 'S', on ? 1u : 0u, with_checksum, with_crlf);
}

}  // namespace imu_board
