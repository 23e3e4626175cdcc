#include "firmware/emu_link.h"

namespace firmware {
namespace emu {

uint8_t crc8(const uint8_t* data, size_t n) {
  // CRC-8, polynomial x^8 + x^2 + x + 1, MSB first.
  uint8_t crc = 0;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = static_cast<uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x07 : crc << 1);
  }
  return crc;
}

size_t encodeRequest(const Request& r, uint8_t* out, size_t cap) {
  const bool write = r.op == kOpWrite;
  if ((!write && r.op != kOpRead) || r.n == 0 || r.n > kMaxI2cTransfer) return 0;
  const size_t len = 7 + (write ? r.n : 0);
  if (len > cap) return 0;
  out[0] = kRequestSync;
  out[1] = r.op;
  out[2] = r.seq;
  out[3] = r.addr;
  out[4] = r.reg;
  out[5] = r.n;
  if (write)
    for (size_t i = 0; i < r.n; ++i) out[6 + i] = r.data[i];
  out[len - 1] = crc8(out + 1, len - 2);
  return len;
}

size_t encodeResponse(const Response& r, uint8_t* out, size_t cap) {
  if (r.n > kMaxI2cTransfer || static_cast<uint8_t>(r.status) > static_cast<uint8_t>(I2cResult::kBadLength)) return 0;
  const size_t len = 5 + r.n;
  if (len > cap) return 0;
  out[0] = kResponseSync;
  out[1] = r.seq;
  out[2] = static_cast<uint8_t>(r.status);
  out[3] = r.n;
  for (size_t i = 0; i < r.n; ++i) out[4 + i] = r.data[i];
  out[len - 1] = crc8(out + 1, len - 2);
  return len;
}

bool RequestParser::feed(uint8_t byte) {
  // Outside a frame only the sync byte counts.
  if (len_ == 0) {
    if (byte != kRequestSync) {
      ++counters_.skipped_bytes;
      return false;
    }
    buf_[len_++] = byte;
    return false;
  }
  buf_[len_++] = byte;
  // Header complete: op and n decide the length.
  if (len_ == 6) {
    const uint8_t op = buf_[1], n = buf_[5];
    if ((op != kOpWrite && op != kOpRead) || n == 0 || n > kMaxI2cTransfer) {
      ++counters_.bad_header;
      rejected_seq_ = (op == kOpWrite || op == kOpRead) ? buf_[2] : -1;
      len_ = 0;
      return false;
    }
    want_ = 7 + (op == kOpWrite ? n : 0);
  }
  if (len_ < 6 || len_ < want_) return false;
  len_ = 0;
  if (crc8(buf_ + 1, want_ - 2) != buf_[want_ - 1]) {
    ++counters_.bad_crc;
    rejected_seq_ = buf_[2];
    return false;
  }
  frame_.op = buf_[1];
  frame_.seq = buf_[2];
  frame_.addr = buf_[3];
  frame_.reg = buf_[4];
  frame_.n = buf_[5];
  if (frame_.op == kOpWrite)
    for (size_t i = 0; i < frame_.n; ++i) frame_.data[i] = buf_[6 + i];
  rejected_seq_ = -1;
  ++counters_.frames;
  return true;
}

bool ResponseParser::feed(uint8_t byte) {
  if (len_ == 0) {
    if (byte != kResponseSync) {
      ++counters_.skipped_bytes;
      return false;
    }
    buf_[len_++] = byte;
    return false;
  }
  buf_[len_++] = byte;
  // Header complete: status and n decide the length.
  if (len_ == 4) {
    if (buf_[2] > static_cast<uint8_t>(I2cResult::kBadLength) || buf_[3] > kMaxI2cTransfer) {
      ++counters_.bad_header;
      len_ = 0;
      return false;
    }
    want_ = 5 + buf_[3];
  }
  if (len_ < 4 || len_ < want_) return false;
  len_ = 0;
  if (crc8(buf_ + 1, want_ - 2) != buf_[want_ - 1]) {
    ++counters_.bad_crc;
    return false;
  }
  frame_.seq = buf_[1];
  frame_.status = static_cast<I2cResult>(buf_[2]);
  frame_.n = buf_[3];
  for (size_t i = 0; i < frame_.n; ++i) frame_.data[i] = buf_[4 + i];
  ++counters_.frames;
  return true;
}

}  // namespace emu
}  // namespace firmware
