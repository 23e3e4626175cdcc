// Board clock -> host time (method in stamp_mapper.h).
#include "imu_board_driver/stamp_mapper.h"

#include <algorithm>
#include <cmath>

namespace imu_board {
namespace {
constexpr double kWrapUs = 4294967296.0;  // 2^32
constexpr double kMinStampStepS = 1e-9;

// The smallest stamp after last: 1 ns later, or the next double where 1 ns is below its
// resolution (ROS wall time, 1.7e9 s, is resolved to 2.4e-7 s).
double stampAfter(double last) { return std::max(last + kMinStampStepS, std::nextafter(last, INFINITY)); }
}  // namespace

StampMapper::StampMapper(const StampMapperConfig& config) : config_(config) {
  config_.max_blocks = std::clamp(config_.max_blocks, 2, kMaxBlocks);
  if (!(config_.block_s > 0)) config_.block_s = 0.5;
  if (!(config_.slew_time_constant_s > 0)) config_.slew_time_constant_s = 1.0;
}

void StampMapper::reset() {
  initialised_ = false;
  have_stamp_ = false;
  last_reset_ = false;
  block_count_ = 0;
  block_head_ = 0;
  current_valid_ = false;
  fitted_ = false;
  drift_ = 0;
  fit_offset_ = 0;
}

void StampMapper::restart(double board_s, double host_s) {
  start_board_s_ = board_s;
  block_count_ = 0;
  block_head_ = 0;
  current_valid_ = false;
  fitted_ = false;
  drift_ = 0;
  running_min_offset_s_ = host_s - board_s;
  fit_offset_ = running_min_offset_s_;
  fit_ref_s_ = board_s;
  applied_offset_s_ = running_min_offset_s_;
  above_since_valid_ = false;
  addToEnvelope(board_s, host_s - board_s);
}

double StampMapper::targetOffset(double board_s) const {
  if (!fitted_) return running_min_offset_s_;
  return fit_offset_ + drift_ * (board_s - fit_ref_s_);
}

void StampMapper::addToEnvelope(double board_s, double offset_s) {
  running_min_offset_s_ = std::min(running_min_offset_s_, offset_s);
  if (current_valid_ && board_s - current_start_s_ < config_.block_s) {
    if (offset_s < current_.offset_s) current_ = Block{board_s, offset_s};
    return;
  }
  if (current_valid_) {
    // Close the block: into the ring, dropping the oldest when full.
    if (block_count_ == config_.max_blocks) {
      block_head_ = (block_head_ + 1) % config_.max_blocks;
      --block_count_;
    }
    blocks_[(block_head_ + block_count_) % config_.max_blocks] = current_;
    ++block_count_;
    refit();
  }
  current_valid_ = true;
  current_start_s_ = board_s;
  current_ = Block{board_s, offset_s};
}

void StampMapper::refit() {
  // Until a few blocks span some time the drift is not observable: keep d = 0 and the
  // running minimum.
  if (block_count_ < 4) return;
  double b[kMaxBlocks], o[kMaxBlocks];
  bool use[kMaxBlocks];
  const double ref = blocks_[(block_head_ + block_count_ - 1) % config_.max_blocks].board_s;
  for (int i = 0; i < block_count_; ++i) {
    const Block& blk = blocks_[(block_head_ + i) % config_.max_blocks];
    b[i] = blk.board_s - ref;
    o[i] = blk.offset_s;
    use[i] = true;
  }
  double offset = 0, slope = 0;
  // Least squares, then once more without blocks far above the line (a block whose
  // every sample was delayed, e.g. by a stall of the host).
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, sb = 0, so = 0;
    for (int i = 0; i < block_count_; ++i) {
      if (!use[i]) continue;
      n += 1;
      sb += b[i];
      so += o[i];
    }
    if (n < 3) break;
    const double mb = sb / n, mo = so / n;
    double sbb = 0, sbo = 0;
    for (int i = 0; i < block_count_; ++i) {
      if (!use[i]) continue;
      sbb += (b[i] - mb) * (b[i] - mb);
      sbo += (b[i] - mb) * (o[i] - mo);
    }
    if (!(sbb > 0)) break;
    slope = sbo / sbb;
    offset = mo - slope * mb;
    if (pass == 1) break;
    double residual[kMaxBlocks];
    int m = 0;
    for (int i = 0; i < block_count_; ++i) residual[m++] = std::fabs(o[i] - (offset + slope * b[i]));
    std::nth_element(residual, residual + m / 2, residual + m);
    const double limit = std::max(5e-4, 4.0 * residual[m / 2]);
    for (int i = 0; i < block_count_; ++i) use[i] = (o[i] - (offset + slope * b[i])) <= limit;
  }
  // A crystal is off by tens of ppm; anything beyond 1000 ppm is a bad fit.
  if (!std::isfinite(slope) || !std::isfinite(offset) || std::fabs(slope) > 1e-3) return;
  drift_ = slope;
  fit_offset_ = offset;
  fit_ref_s_ = ref;
  fitted_ = true;
}

double StampMapper::map(uint32_t ts_us, double host_receive_s) {
  last_reset_ = false;
  if (!std::isfinite(host_receive_s)) host_receive_s = last_host_s_;
  if (!initialised_) {
    initialised_ = true;
    last_reset_ = true;
    last_ts_ = ts_us;
    last_board_us_ = ts_us;
    last_host_s_ = host_receive_s;
    const double board_s = static_cast<double>(ts_us) * 1e-6;
    restart(board_s, host_receive_s);
    last_board_s_ = board_s;
    double stamp = board_s + applied_offset_s_;
    if (have_stamp_ && stamp <= last_stamp_s_) stamp = stampAfter(last_stamp_s_);
    last_stamp_s_ = stamp;
    have_stamp_ = true;
    return stamp;
  }

  const uint32_t forward = ts_us - last_ts_;  // modulo 2^32
  const double host_elapsed_us = (host_receive_s - last_host_s_) * 1e6;
  bool board_reset = false;
  uint64_t board_us = last_board_us_;
  if (host_elapsed_us > kWrapUs / 4) {
    // After a long silence (over 18 min) the counter may have wrapped any number of
    // times: take the number of wraps that best matches the host's elapsed time (a
    // board that restarted meanwhile is caught by the residual check below).
    const double wraps = std::max(0.0, std::floor((host_elapsed_us - forward) / kWrapUs + 0.5));
    board_us = last_board_us_ + static_cast<uint64_t>(forward + wraps * kWrapUs);
  } else if (forward >= 0x80000000u) {
    const double back_s = (kWrapUs - forward) * 1e-6;
    if (back_s > config_.reset_backward_s) board_reset = true;
    // a tiny step back: keep the board time where it was (the stamp still moves on)
  } else {
    board_us = last_board_us_ + forward;
  }
  const double board_s = static_cast<double>(board_us) * 1e-6;

  if (!board_reset) {
    // Host minus predicted host: the sample's delay, never far below zero. Far below:
    // the board clock leapt ahead. Far above for a long stretch: it restarted meanwhile.
    const double residual = (host_receive_s - board_s) - targetOffset(board_s);
    if (residual < -config_.max_step_s) {
      board_reset = true;
    } else if (residual > config_.reset_mismatch_s) {
      if (!above_since_valid_) {
        above_since_valid_ = true;
        above_since_s_ = board_s;
      } else if (board_s - above_since_s_ > 1.0) {
        board_reset = true;
      }
    } else {
      above_since_valid_ = false;
    }
  }

  last_ts_ = ts_us;
  last_host_s_ = host_receive_s;
  if (board_reset) {
    ++resets_;
    last_reset_ = true;
    const double new_board_s = static_cast<double>(ts_us) * 1e-6;
    last_board_us_ = ts_us;
    restart(new_board_s, host_receive_s);
    last_board_s_ = new_board_s;
    double stamp = new_board_s + applied_offset_s_;
    if (stamp <= last_stamp_s_) stamp = stampAfter(last_stamp_s_);
    last_stamp_s_ = stamp;
    return stamp;
  }

  last_board_us_ = board_us;
  addToEnvelope(board_s, host_receive_s - board_s);

  // Follow the fitted drift, and slew towards the target by a bounded amount.
  const double dt = board_s - last_board_s_;
  last_board_s_ = board_s;
  double predicted = applied_offset_s_ + drift_ * dt;
  const double error = targetOffset(board_s) - predicted;
  if (std::fabs(error) > config_.max_step_s) {
    predicted += error;
  } else {
    // First-order approach with time constant slew_time_constant_s, capped at max_slew.
    const bool acquiring = board_s - start_board_s_ < config_.acquire_s &&
                           std::fabs(error) > config_.acquire_min_error_s;
    const double limit = (acquiring ? config_.acquire_max_slew : config_.max_slew) * dt;
    const double fraction = acquiring ? 1.0 : std::min(1.0, dt / config_.slew_time_constant_s);
    predicted += std::clamp(error * fraction, -limit, limit);
  }
  applied_offset_s_ = predicted;
  double stamp = board_s + applied_offset_s_;
  if (stamp <= last_stamp_s_) stamp = stampAfter(last_stamp_s_);
  last_stamp_s_ = stamp;
  return stamp;
}

}  // namespace imu_board
