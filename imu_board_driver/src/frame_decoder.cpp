// Streaming decoder of the board's frames; the rules are in frame_decoder.h.
#include "imu_board_driver/frame_decoder.h"

#include <algorithm>
#include <cstring>

namespace imu_board {
namespace {

inline int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

inline bool isPrintable(unsigned char c) { return c >= 0x20 && c <= 0x7E; }
// A byte that needs no decision inside a frame.
inline bool isOrdinary(unsigned char c) { return isPrintable(c) && c != '$' && c != '*'; }

void appendCounter(std::string& s, const char* name, uint64_t v, bool comma = true) {
  s += '"';
  s += name;
  s += "\":";
  s += std::to_string(v);
  if (comma) s += ',';
}

}  // namespace

FrameDecoder::FrameDecoder(const DecoderConfig& config) : config_(config) {}

void FrameDecoder::reset() {
  state_ = State::kIdle;
  len_ = 0;
  last_star_ = -1;
}

void FrameDecoder::startFrame() {
  state_ = State::kInFrame;
  len_ = 0;
  last_star_ = -1;
}

void FrameDecoder::drop(uint64_t DecoderCounters::*reason) {
  ++(counters_.*reason);
  ++counters_.frames_dropped;
  state_ = State::kSkipping;
  len_ = 0;
  last_star_ = -1;
}

bool FrameDecoder::endsWithStarOrStarHex(size_t& star) const {
  if (len_ >= 1 && buf_[len_ - 1] == '*') {
    star = len_ - 1;
    return true;
  }
  if (len_ >= 3 && buf_[len_ - 3] == '*' && hexValue(buf_[len_ - 2]) >= 0 &&
      hexValue(buf_[len_ - 1]) >= 0) {
    star = len_ - 3;
    return true;
  }
  return false;
}

bool FrameDecoder::codeValid(char dst, char code) const {
  const auto in = [code](std::string_view codes) {
    return codes.find(code) != std::string_view::npos;
  };
  if (dst == kHostAddress) return in(config_.host_codes);
  if (dst == kBoardAddress) return in(config_.board_codes);
  return in(config_.host_codes) || in(config_.board_codes);
}

void FrameDecoder::complete(size_t star, std::vector<Frame>& out) {
  const size_t digits = len_ - star - 1;  // 0 or 2, checked by the callers
  if (star < 3) {
    drop(&DecoderCounters::malformed);
    return;
  }
  if (digits == 2) {
    uint8_t sum = 0;
    for (size_t i = 0; i < star; ++i) sum ^= static_cast<uint8_t>(buf_[i]);
    const int expected = hexValue(buf_[star + 1]) * 16 + hexValue(buf_[star + 2]);
    if (sum != expected) {
      ++counters_.checksum_errors;
      drop(&DecoderCounters::bad_checksum);
      return;
    }
  }
  const size_t payload_len = star - 3;
  if (payload_len > kMaxPayloadLen) {
    drop(&DecoderCounters::too_long);
    return;
  }
  const char dst = buf_[0];
  const char code = buf_[2];
  if (config_.accept_dst != '\0' && dst != config_.accept_dst) {
    drop(&DecoderCounters::wrong_destination);
    return;
  }
  if (!codeValid(dst, code)) {
    drop(&DecoderCounters::unknown_code);
    return;
  }
  out.emplace_back();
  Frame& f = out.back();
  f.dst = dst;
  f.src = buf_[1];
  f.code = code;
  f.payload_len = static_cast<uint16_t>(payload_len);
  std::memcpy(f.payload, buf_ + 3, payload_len);
  f.payload[payload_len] = '\0';
  f.had_checksum = (digits == 2);
  ++counters_.frames_decoded;
  state_ = State::kIdle;
  len_ = 0;
  last_star_ = -1;
}

void FrameDecoder::feed(const char* data, size_t n, std::vector<Frame>& out) {
  size_t i = 0;
  while (i < n) {
    if (state_ != State::kInFrame) {
      // Between frames (or after a drop): skip to the next '$'.
      const void* dollar = std::memchr(data + i, '$', n - i);
      const size_t stop = dollar ? static_cast<size_t>(static_cast<const char*>(dollar) - data) : n;
      for (size_t k = i; k < stop; ++k) {
        if (data[k] != '\r' && data[k] != '\n') ++counters_.bytes_skipped;
      }
      if (!dollar) return;
      i = stop + 1;
      startFrame();
      continue;
    }
    // Inside a frame: copy the run of ordinary bytes (printable, not '$' or '*') up to
    // the frame's size limit in one go.
    {
      const size_t room = kMaxFrameLen - 1 - len_;  // '$' + len_ + room <= 256
      const size_t avail = n - i;
      const size_t scan = room < avail ? room : avail;
      const unsigned char* const run = reinterpret_cast<const unsigned char*>(data + i);
      size_t k = 0;
      while (k < scan && isOrdinary(run[k])) ++k;
      std::memcpy(buf_ + len_, run, k);
      len_ += k;
      i += k;
      if (i == n) return;
      if (k == room && isPrintable(static_cast<unsigned char>(data[i])) && data[i] != '$') {
        drop(&DecoderCounters::too_long);  // one more frame byte would pass 256
        continue;
      }
    }
    const unsigned char c = static_cast<unsigned char>(data[i]);
    if (c == '*') {
      last_star_ = static_cast<long>(len_);
      buf_[len_++] = '*';
      ++i;
      continue;
    }
    ++i;
    if (c == '$') {
      size_t star;
      if (endsWithStarOrStarHex(star)) {
        complete(star, out);
        startFrame();
      } else if (len_ == 3 && buf_[2] == 'G' && buf_[0] != kBoardAddress) {
        buf_[len_++] = '$';  // the NMEA sentence of a GPS frame starts the payload
      } else {
        drop(&DecoderCounters::truncated);
        startFrame();
      }
    } else if (c == '\r' || c == '\n') {
      if (last_star_ < 0) {
        drop(&DecoderCounters::truncated);
      } else {
        const size_t star = static_cast<size_t>(last_star_);
        const size_t digits = len_ - star - 1;
        if (digits == 0 ||
            (digits == 2 && hexValue(buf_[star + 1]) >= 0 && hexValue(buf_[star + 2]) >= 0)) {
          complete(star, out);
        } else {
          drop(&DecoderCounters::malformed);
        }
      }
      state_ = State::kIdle;
    } else {
      drop(&DecoderCounters::bad_byte);
    }
  }
}

void FrameDecoder::finish(std::vector<Frame>& out) {
  if (state_ == State::kInFrame) {
    size_t star;
    if (endsWithStarOrStarHex(star)) {
      complete(star, out);
    } else {
      drop(&DecoderCounters::truncated);
    }
  }
  state_ = State::kIdle;
  len_ = 0;
  last_star_ = -1;
}

void FrameDecoder::onUnknownField(std::string_view name) {
  if (name == "st") return;  // the board's status flags: text, read by the driver
  // FNV-1a: distinct names are remembered as 64-bit hashes in a sorted, capped vector
  // (a collision would merely undercount by one).
  uint64_t h = 1469598103934665603ull;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  const auto it = std::lower_bound(unknown_hashes_.begin(), unknown_hashes_.end(), h);
  if (it != unknown_hashes_.end() && *it == h) return;
  if (unknown_hashes_.size() >= kMaxUnknownHashes) return;  // saturated: stop counting
  unknown_hashes_.insert(it, h);
  ++counters_.unknown_fields;
  if (unknown_names_.size() < kMaxUnknownNames) unknown_names_.emplace_back(name);
}

void FrameDecoder::onBadValue(FieldId, std::string_view) { ++counters_.bad_values; }

bool FrameDecoder::parseData(const Frame& frame, DataFields& fields) {
  if (frame.code != 'D') {
    fields.clear();
    return false;
  }
  parseDataFields(frame.payload_view(), fields, this);
  if (fields.has(FieldId::n)) {
    const double v = fields.get(FieldId::n);
    if (v >= 0 && v <= 65535 && fields.isIntegral(FieldId::n)) {
      const uint32_t n = static_cast<uint32_t>(v);
      if (have_last_n_) {
        const uint32_t step = (n - last_n_) & 0xFFFFu;
        // A step of 0 is a repeat; a step over half the range is the counter going
        // back (board reset): neither is a loss.
        if (step != 0 && step < 0x8000u) counters_.samples_lost += step - 1;
      }
      last_n_ = n;
      have_last_n_ = true;
    }
  }
  return true;
}

std::string FrameDecoder::countersJson() const {
  const DecoderCounters& c = counters_;
  std::string s;
  s.reserve(400);
  s += '{';
  appendCounter(s, "frames_decoded", c.frames_decoded);
  appendCounter(s, "frames_dropped", c.frames_dropped);
  s += "\"drops\":{";
  appendCounter(s, "too_long", c.too_long);
  appendCounter(s, "bad_byte", c.bad_byte);
  appendCounter(s, "bad_checksum", c.bad_checksum);
  appendCounter(s, "truncated", c.truncated);
  appendCounter(s, "malformed", c.malformed);
  appendCounter(s, "wrong_destination", c.wrong_destination);
  appendCounter(s, "unknown_code", c.unknown_code, false);
  s += "},";
  appendCounter(s, "bytes_skipped", c.bytes_skipped);
  appendCounter(s, "checksum_errors", c.checksum_errors);
  appendCounter(s, "unknown_fields", c.unknown_fields);
  appendCounter(s, "bad_values", c.bad_values);
  appendCounter(s, "samples_lost", c.samples_lost, false);
  s += '}';
  return s;
}

}  // namespace imu_board
