#include "imu_board_driver/sim/output_queue.h"

#include <cstring>

namespace imu_board {
namespace sim {

OutputQueue::OutputQueue(size_t max_bytes) : max_bytes_(max_bytes) {
  buf_.reserve(64 * 1024);
  ends_.resize(4096);
}

bool OutputQueue::appendFrame(const char* data, size_t n, char code) {
  if (size() + n > max_bytes_) {
    ++counters_.frames_overflowed;
    return false;
  }
  appendRaw(data, n);
  if (ends_count_ == ends_.size()) {  // grow the ring (rare): unroll it into a bigger one
    std::vector<FrameEnd> bigger(ends_.size() * 2);
    for (size_t i = 0; i < ends_count_; ++i) bigger[i] = ends_[(ends_head_ + i) % ends_.size()];
    ends_.swap(bigger);
    ends_head_ = 0;
  }
  ends_[(ends_head_ + ends_count_) % ends_.size()] = {consumed_total_ + size(), code};
  ++ends_count_;
  return true;
}

void OutputQueue::appendRaw(const char* data, size_t n) {
  if (head_ > 0 && head_ >= buf_.size() / 2) compact();
  buf_.insert(buf_.end(), data, data + n);
}

void OutputQueue::compact() {
  size_t remaining = buf_.size() - head_;
  std::memmove(buf_.data(), buf_.data() + head_, remaining);
  buf_.resize(remaining);
  head_ = 0;
}

void OutputQueue::consume(size_t n) {
  if (n > size()) n = size();
  head_ += n;
  consumed_total_ += n;
  counters_.bytes_written += n;
  while (ends_count_ > 0 && ends_[ends_head_].end <= consumed_total_) {
    char code = ends_[ends_head_].code;
    ++counters_.frames_sent;
    if (code == 'D') ++counters_.data_frames_sent;
    if (code == 'G') ++counters_.gps_frames_sent;
    ends_head_ = (ends_head_ + 1) % ends_.size();
    --ends_count_;
  }
  if (head_ == buf_.size()) {
    buf_.clear();
    head_ = 0;
  }
}

void OutputQueue::discard() {
  counters_.frames_discarded += ends_count_;
  ends_count_ = 0;
  ends_head_ = 0;
  consumed_total_ += size();
  buf_.clear();
  head_ = 0;
}

}  // namespace sim
}  // namespace imu_board
