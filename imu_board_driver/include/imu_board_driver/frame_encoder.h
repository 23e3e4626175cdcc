// Encoder of the board's ASCII frames (board-protocol.md). PORTABLE: the firmware and
// the virtual board use the same code, so it has no heap, no exceptions, no iostream,
// no printf family (newlib's float printf pulls in malloc), and builds with
// arm-none-eabi-g++ -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -fno-exceptions
// -fno-rtti. Only <stddef.h>/<stdint.h> are needed.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace imu_board {

// Writes "$" DST SRC CODE payload "*" [HH] [CR LF] into out and returns its length, or
// 0 (nothing usable written) when it does not fit in cap, when len exceeds the
// protocol's 240 payload bytes, or when the payload holds a byte outside 0x20..0x7E.
// A NUL is appended when there is room for it (not counted in the length).
size_t encodeFrame(char* out, size_t cap, char dst, char src, char code,
                   const char* payload, size_t len, bool with_checksum, bool with_crlf);

// XOR of the bytes, as in the frame checksum.
uint8_t frameChecksum(const char* data, size_t len);

// Appends "name:value," pairs of a D frame's payload into a fixed buffer. Once a pair
// does not fit (or a value is not finite) ok() turns false and stays false until
// clear(); the payload holds only the pairs that fitted before.
class DataFrameWriter {
 public:
  static constexpr size_t kCapacity = 240;  // protocol payload limit

  DataFrameWriter() { clear(); }
  void clear() { len_ = 0; ok_ = true; buf_[0] = '\0'; }

  bool addInt(const char* name, int64_t value);
  // value with a fixed number of decimals (0..9), rounded half away from zero;
  // "-0.50" style output. Non-finite values or |value| * 10^decimals >= 9.2e18 fail.
  bool addFloat(const char* name, double value, int decimals);
  bool addFloat(const char* name, float value, int decimals) {
    return addFloat(name, static_cast<double>(value), decimals);
  }

  const char* payload() const { return buf_; }
  size_t size() const { return len_; }
  bool ok() const { return ok_; }

  // The complete frame (code D) from this payload, as encodeFrame; 0 when !ok().
  size_t encode(char* out, size_t cap, char dst, char src, bool with_checksum,
                bool with_crlf) const;

 private:
  bool appendName(const char* name, size_t& pos);
  bool appendChar(char c, size_t& pos);
  bool appendUnsigned(uint64_t v, int min_digits, size_t& pos);

  char buf_[kCapacity + 1];
  size_t len_;
  bool ok_;
};

// Host -> board commands (board-protocol.md section 3), DST 'C', SRC 'P'.
// Each returns the frame length, 0 on overflow or an argument out of range.
size_t encodeRequest(char* out, size_t cap, int kind /* 1..3 */, bool with_checksum = false,
                     bool with_crlf = false);
size_t encodeGather(char* out, size_t cap, uint32_t count /* 1..kMaxGatherCount */,
                    bool with_checksum = false, bool with_crlf = false);
size_t encodeStreaming(char* out, size_t cap, bool on, bool with_checksum = false,
                       bool with_crlf = false);

constexpr uint32_t kMaxGatherCount = 100000;

}  // namespace imu_board
