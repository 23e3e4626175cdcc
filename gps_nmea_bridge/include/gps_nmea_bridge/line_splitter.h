// Streaming splitter: turns raw serial bytes into candidate NMEA frames ("$...", without
// the line end). ROS-free, no heap, bounded memory.
//
// Rules (each chosen so that a damaged stream resynchronises at the next good sentence):
// - A frame starts at '$'. Bytes outside a frame are noise and only counted.
// - CR or LF ends a frame (CR LF, CR-only and LF-only line ends all work).
// - A '$' inside a frame means the frame was cut off (receiver reset, lost bytes, or a
//   doubled "$$"): the cut-off part is dropped and counted as truncated, and a new frame
//   starts at this '$'.
// - A frame longer than kMaxFrameLength bytes is dropped and counted as over-long. NMEA
//   0183 allows 82 bytes with CR LF; real receivers exceed it, so like gpsd we accept up
//   to 102 bytes with CR LF (100 without).
// - Any other byte, printable or not, stays in the frame; the checksum rejects damage.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace gps_nmea {

struct SplitterCounters {
  uint64_t frames = 0;       // frames handed out
  uint64_t truncated = 0;    // frames cut off by a '$' before their line end
  uint64_t overlong = 0;     // frames dropped for exceeding kMaxFrameLength
  uint64_t noise_bytes = 0;  // bytes outside any frame (line ends not counted)
};

class LineSplitter {
 public:
  static constexpr std::size_t kMaxFrameLength = 100;

  // Feeds bytes; calls on_frame(std::string_view frame) for each complete frame. The
  // view is valid only during the call.
  template <class OnFrame>
  void feed(const char* data, std::size_t size, OnFrame&& on_frame);

  // Hands out a frame still in progress at the end of the input (a file without a final
  // line end); a no-op when none.
  template <class OnFrame>
  void finish(OnFrame&& on_frame);

  // Forgets a frame in progress (e.g. after the serial port was reopened).
  void reset() { state_ = State::kIdle; length_ = 0; }

  const SplitterCounters& counters() const { return counters_; }

 private:
  enum class State : uint8_t { kIdle, kInFrame, kSkipping };
  State state_ = State::kIdle;
  std::size_t length_ = 0;
  char buffer_[kMaxFrameLength];
  SplitterCounters counters_;
};

template <class OnFrame>
void LineSplitter::feed(const char* data, std::size_t size, OnFrame&& on_frame) {
  for (std::size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (c == '$') {
      if (state_ == State::kInFrame) ++counters_.truncated;
      state_ = State::kInFrame;
      buffer_[0] = c;
      length_ = 1;
      continue;
    }
    if (c == '\r' || c == '\n') {
      if (state_ == State::kInFrame) {
        ++counters_.frames;
        on_frame(std::string_view(buffer_, length_));
      }
      state_ = State::kIdle;
      length_ = 0;
      continue;
    }
    switch (state_) {
      case State::kIdle:
        ++counters_.noise_bytes;
        break;
      case State::kInFrame:
        if (length_ == kMaxFrameLength) {
          ++counters_.overlong;
          state_ = State::kSkipping;
        } else {
          buffer_[length_++] = c;
        }
        break;
      case State::kSkipping:
        break;
    }
  }
}

template <class OnFrame>
void LineSplitter::finish(OnFrame&& on_frame) {
  if (state_ == State::kInFrame) {
    ++counters_.frames;
    on_frame(std::string_view(buffer_, length_));
  }
  reset();
}

}  // namespace gps_nmea
