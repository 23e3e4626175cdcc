// Wire format of the emulation backend: I2C register transactions as small framed,
// checksummed requests and responses over a UART (USART2 under QEMU) between the
// firmware and the host's sensor server. PORTABLE: the firmware encodes requests and
// parses responses, the server parses requests and encodes responses, with this code.
//
// request : 0xA5  op('W'|'R')  seq  addr  reg  n  [n data bytes if 'W']  crc
// response: 0x5A  seq  status(I2cResult)  n  [n data bytes]  crc
// n is 1..kMaxI2cTransfer (the byte count to write or read; a response to a write and
// any refusal carry n = 0); crc is CRC-8 (polynomial 0x07, initial 0) of every byte
// after the sync byte. A parser resynchronises at the next sync byte after any bad
// byte, so a malformed transaction costs that transaction only.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "firmware/i2c_bus.h"

namespace firmware {
namespace emu {

constexpr uint8_t kRequestSync = 0xA5;
constexpr uint8_t kResponseSync = 0x5A;
constexpr uint8_t kOpWrite = 'W';
constexpr uint8_t kOpRead = 'R';
constexpr size_t kMaxFrame = 7 + kMaxI2cTransfer;

uint8_t crc8(const uint8_t* data, size_t n);

struct Request {
  uint8_t op = 0, seq = 0, addr = 0, reg = 0, n = 0;
  uint8_t data[kMaxI2cTransfer];
};

struct Response {
  uint8_t seq = 0;
  I2cResult status = I2cResult::kOk;
  uint8_t n = 0;
  uint8_t data[kMaxI2cTransfer];
};

// Encoders: the frame's length, 0 when the content is invalid or does not fit in cap.
size_t encodeRequest(const Request& r, uint8_t* out, size_t cap);
size_t encodeResponse(const Response& r, uint8_t* out, size_t cap);

struct ParserCounters {
  uint32_t frames = 0;
  uint32_t skipped_bytes = 0;  // outside a frame (noise, before a sync byte)
  uint32_t bad_header = 0;     // unknown op / status, n out of range
  uint32_t bad_crc = 0;
};

// Byte-at-a-time parsers. feed() returns true when a complete, valid frame is in frame().
class RequestParser {
 public:
  bool feed(uint8_t byte);
  const Request& frame() const { return frame_; }
  const ParserCounters& counters() const { return counters_; }
  // The sequence number of the last rejected frame whose header was intact, for a
  // refusal response; -1 when the last frame was not rejected or had no header.
  int lastRejectedSeq() const { return rejected_seq_; }

 private:
  uint8_t buf_[kMaxFrame];
  size_t len_ = 0, want_ = 0;
  Request frame_;
  ParserCounters counters_;
  int rejected_seq_ = -1;
};

class ResponseParser {
 public:
  bool feed(uint8_t byte);
  const Response& frame() const { return frame_; }
  const ParserCounters& counters() const { return counters_; }
  void reset() { len_ = 0; }

 private:
  uint8_t buf_[kMaxFrame];
  size_t len_ = 0, want_ = 0;
  Response frame_;
  ParserCounters counters_;
};

}  // namespace emu
}  // namespace firmware
