// Streaming decoder of the board's ASCII frames, exactly per board-protocol.md section 1.
//
// Delimiting (summary of the protocol page, with this implementation's reading):
// - A frame starts at '$'. DST, SRC and CODE are the next three bytes.
// - It ends at the last '*' before CR or LF; the bytes between that '*' and the CR/LF
//   must be empty or two hex digits (the optional checksum), otherwise it is malformed.
// - Without CR/LF it ends at a '*' followed by '$', or at "*HH" followed by '$' (seen
//   while streaming) or by the end of input (finish()). A '*' right before the end of
//   input also ends a frame in finish().
// - A G frame towards the host carries a whole NMEA sentence: a '$' as its first
//   payload byte belongs to the payload. Any other '$' inside a frame that has not
//   ended starts a new frame; the interrupted one is dropped as truncated. So a lost
//   CR LF costs at most that one frame, never the next line.
// - A frame longer than kMaxFrameLen (256) bytes from '$' through the checksum digits
//   (CR LF not counted), or a payload over 240 bytes, is dropped as too_long at once.
//   A byte outside 0x20..0x7E (other than CR/LF) inside a frame drops it as bad_byte.
//   After any drop decoding resumes at the next '$'.
// - The checksum is the XOR of every byte after '$' and before the final '*', two hex
//   digits in either case; a mismatch drops the frame (bad_checksum).
// - Bytes between frames are skipped and counted (CR and LF are not counted: they are
//   the frames' terminators).
// Then the frame is validated: DST must be the accepted destination (unless any is
// accepted), CODE must be valid for the frame's direction.
//
// feed() appends decoded frames to a caller-owned vector: no heap allocation per frame
// (the vector grows amortised; reuse it). The internal buffer never exceeds
// kMaxFrameLen + a few bytes whatever the input.
//
// D-frame payloads are NOT parsed by feed(): call parseData() once per D frame, in
// stream order; it fills DataFields and updates the unknown_fields and samples_lost
// counters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "imu_board_driver/data_fields.h"
#include "imu_board_driver/frame.h"

namespace imu_board {

struct DecoderConfig {
  // Only frames with this DST are accepted; '\0' accepts any destination.
  char accept_dst = kHostAddress;
  // Codes valid in frames addressed to the host (board -> PC) and to the board
  // (PC -> board). Frames to any other address (only when accept_dst is '\0') may
  // carry any code of either list.
  std::string_view host_codes = "DGEL";
  std::string_view board_codes = "RGS";
};

struct DecoderCounters {
  uint64_t frames_decoded = 0;
  uint64_t frames_dropped = 0;  // sum of the drop reasons below
  uint64_t too_long = 0;
  uint64_t bad_byte = 0;
  uint64_t bad_checksum = 0;
  uint64_t truncated = 0;         // interrupted by a new '$' or the end of input, or no '*'
  uint64_t malformed = 0;         // shorter than DST SRC CODE, or junk after the last '*'
  uint64_t wrong_destination = 0;
  uint64_t unknown_code = 0;
  uint64_t bytes_skipped = 0;     // bytes outside frames (CR/LF not counted)
  uint64_t checksum_errors = 0;   // same as bad_checksum, kept under the common name
  uint64_t unknown_fields = 0;    // distinct unknown field names seen by parseData()
                                  // (saturates at FrameDecoder::kMaxUnknownHashes)
  uint64_t bad_values = 0;        // known fields dropped because the value did not parse
  uint64_t samples_lost = 0;      // gaps in the n counter of D frames (wraps at 2^16)
};

class FrameDecoder : private UnknownFieldSink {
 public:
  explicit FrameDecoder(const DecoderConfig& config = DecoderConfig());

  // Decodes n more bytes of the stream, appending every completed frame to out.
  void feed(const char* data, size_t n, std::vector<Frame>& out);
  // End of input: completes a frame that ended with '*' or "*HH" and drops (truncated)
  // one that did not. The decoder can be fed again afterwards (new stream).
  void finish(std::vector<Frame>& out);
  // Forgets a partial frame (e.g. after a reconnect) without counting it.
  void reset();

  // Parses a D frame's payload into fields and updates unknown_fields, bad_values and
  // samples_lost. Returns false (fields cleared) if the frame is not a D frame.
  bool parseData(const Frame& frame, DataFields& fields);

  const DecoderCounters& counters() const { return counters_; }
  // The counters as one JSON object, e.g. {"frames_decoded":3,...,"drops":{...}}.
  std::string countersJson() const;
  // The first kMaxUnknownNames distinct unknown field names seen (for messages).
  const std::vector<std::string>& unknownFieldNames() const { return unknown_names_; }
  static constexpr size_t kMaxUnknownNames = 64;
  // Distinct names are counted up to this many (memory stays bounded under garbage);
  // beyond it unknown_fields stops growing.
  static constexpr size_t kMaxUnknownHashes = 4096;

  // Upper bound of the internal buffer, for tests.
  size_t bufferCapacity() const { return sizeof(buf_); }

 private:
  enum class State : uint8_t { kIdle, kInFrame, kSkipping };

  void onUnknownField(std::string_view name) override;
  void onBadValue(FieldId id, std::string_view text) override;

  void startFrame();
  void drop(uint64_t DecoderCounters::*reason);
  // Completes the frame in buf_ whose final '*' is at star (index into buf_), with
  // checksum digits in buf_[star+1 .. len_) (0 or 2 of them).
  void complete(size_t star, std::vector<Frame>& out);
  bool endsWithStarOrStarHex(size_t& star) const;
  bool codeValid(char dst, char code) const;

  DecoderConfig config_;
  DecoderCounters counters_;
  State state_ = State::kIdle;
  // Bytes of the current frame after '$' (DST SRC CODE payload '*' HH).
  char buf_[kMaxFrameLen + 4];
  size_t len_ = 0;
  long last_star_ = -1;  // index in buf_ of the last '*', -1 if none yet

  bool have_last_n_ = false;
  uint32_t last_n_ = 0;
  std::vector<std::string> unknown_names_;
  std::vector<uint64_t> unknown_hashes_;  // sorted
};

}  // namespace imu_board
