// Bytes waiting to be written to the serial line, with the frame boundaries in them, so
// that a frame counts as sent only once its last byte has been written. Bounded: when
// more than max_bytes are queued (nobody reads the line) new frames are refused and
// counted, like a board whose USB buffer is full. Storage is reused: no allocation per
// frame once warmed up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace imu_board {
namespace sim {

struct LineCounters {
  uint64_t frames_sent = 0;        // every complete frame written (all codes)
  uint64_t data_frames_sent = 0;   // D frames among them
  uint64_t gps_frames_sent = 0;    // G frames among them
  uint64_t frames_discarded = 0;   // queued but thrown away by a disconnect
  uint64_t frames_overflowed = 0;  // refused because the queue was full
  uint64_t bytes_written = 0;
};

class OutputQueue {
 public:
  explicit OutputQueue(size_t max_bytes = 4u << 20);

  // A complete frame (code is its CODE letter). False if refused (queue full).
  bool appendFrame(const char* data, size_t n, char code);
  // Bytes that are not a sent frame (garbage, truncated or garbled frames): always kept.
  void appendRaw(const char* data, size_t n);

  const char* data() const { return buf_.data() + head_; }
  size_t size() const { return buf_.size() - head_; }
  bool empty() const { return size() == 0; }
  // n bytes from data() were written.
  void consume(size_t n);
  // Drops everything queued (the line went away).
  void discard();

  const LineCounters& counters() const { return counters_; }

 private:
  struct FrameEnd {
    uint64_t end;  // absolute byte offset one past the frame's last byte
    char code;
  };
  void compact();

  size_t max_bytes_;
  std::vector<char> buf_;
  size_t head_ = 0;
  uint64_t consumed_total_ = 0;  // absolute offset of buf_[head_]
  std::vector<FrameEnd> ends_;   // ring
  size_t ends_head_ = 0, ends_count_ = 0;
  LineCounters counters_;
};

}  // namespace sim
}  // namespace imu_board
