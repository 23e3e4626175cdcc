// Maps the board clock ts (uint32 microseconds, wraps at 2^32) onto host time.
//
// Method. Each sample k gives a pair (board time b_k, host receive time h_k) with
//   h_k = o + (1 + d) * b_k + delay_k,   delay_k >= 0 (serial / USB / scheduler buffering),
// so the offset h_k - b_k plotted against b_k lies ABOVE the line o + d * b_k, and its
// lower envelope is that line. The mapper keeps, for blocks of block_s of board time,
// the sample with the smallest h - b (the least-delayed one), and fits the line through
// the last max_blocks block minima by least squares: that gives the offset o and the
// drift d (the board crystal's error, in ppm) without the delays showing up.
// Before two blocks exist the running minimum of h - b is used with d = 0.
//
// Output stamps follow b_k + applied offset. The applied offset moves with the fitted
// drift plus a correction towards the fitted line: first order with time constant
// slew_time_constant_s (1 s), and at most max_slew (a fraction of elapsed board time,
// default 1%), so a new fit or the first second of
// convergence never shows as a jump in the sample spacing (at 400 Hz a correction
// changes one spacing by at most 25 us). Stamps are strictly increasing (>= 1 ns apart).
//
// ts is unwrapped to 64 bits; a step is taken modulo 2^32 (forward if under 2^31) and,
// when the host saw a gap of over 18 minutes, the number of wraps is chosen to match
// the host's elapsed time.
// A board reset is detected when ts goes back by more than reset_backward_s, when a
// sample arrives more than max_step_s EARLIER than the fitted line predicts (the board
// clock leapt forward), or when samples keep arriving more than reset_mismatch_s later
// than predicted for over 1 s of board time (the board restarted while unplugged; a
// short host stall does not last): the estimator starts over (stamps still never go
// backwards) and the call reports it.
#pragma once

#include <cstdint>

namespace imu_board {

struct StampMapperConfig {
  double block_s = 0.5;            // board time per lower-envelope block
  int max_blocks = 60;             // fit window: 60 * 0.5 s = 30 s
  double max_slew = 0.01;          // max offset correction per second of board time
  double slew_time_constant_s = 1.0; // corrections approach the fitted line this fast
  double max_step_s = 0.5;         // larger offset error: jump instead of slewing
  // Acquisition: for the first acquire_s of board time after a (re)start the offset may
  // move by up to acquire_max_slew per second. The first samples are often the most
  // delayed of all (a backlog in the port's buffer when the driver opens it: hundreds
  // of ms); at 1 % that error would take a minute to leave the stamps. Only errors
  // above acquire_min_error_s take the fast path, so ordinary jitter never changes the
  // spacing by more than the 1 % of max_slew.
  double acquire_s = 3.0;
  double acquire_max_slew = 0.5;
  double acquire_min_error_s = 0.025;
  double reset_backward_s = 0.001; // ts going back more than this: board reset
  double reset_mismatch_s = 2.0;   // samples this much later than predicted, for 1 s: reset
};

class StampMapper {
 public:
  explicit StampMapper(const StampMapperConfig& config = StampMapperConfig());

  // Host stamp (s) for a sample with board time ts_us received at host_receive_s.
  double map(uint32_t ts_us, double host_receive_s);

  // True if the last map() call detected a board reset (or was the first call).
  bool lastWasReset() const { return last_reset_; }
  uint64_t resetCount() const { return resets_; }  // first sample not counted
  double driftPpm() const { return drift_ * 1e6; }
  // Offset now applied to stamps: stamp = board_s + appliedOffsetS().
  double appliedOffsetS() const { return applied_offset_s_; }
  // Unwrapped board time of the last sample, seconds since the board start.
  double boardTimeS() const { return static_cast<double>(last_board_us_) * 1e-6; }
  // Forget everything, including the last stamp (the next sample starts over, not
  // counted as a reset). Call it when HOST time jumps backwards (bag loop, /clock
  // restart): otherwise stamps would be held just above the last one until host time
  // catches up, since they never go backwards.
  void reset();

 private:
  struct Block {
    double board_s;
    double offset_s;  // min of h - b in the block
  };
  void restart(double board_s, double host_s);
  void addToEnvelope(double board_s, double offset_s);
  void refit();
  double targetOffset(double board_s) const;

  StampMapperConfig config_;
  bool initialised_ = false;
  bool last_reset_ = false;
  uint64_t resets_ = 0;
  uint32_t last_ts_ = 0;
  uint64_t last_board_us_ = 0;
  double last_host_s_ = 0;
  double last_stamp_s_ = 0;
  bool have_stamp_ = false;
  double applied_offset_s_ = 0;  // stamp = board_s + applied offset
  double last_board_s_ = 0;

  // Lower envelope: ring of block minima plus the block being filled.
  static constexpr int kMaxBlocks = 256;
  Block blocks_[kMaxBlocks];
  int block_count_ = 0;
  int block_head_ = 0;  // index of the oldest block
  bool current_valid_ = false;
  Block current_{};
  double current_start_s_ = 0;
  double running_min_offset_s_ = 0;

  double fit_offset_ = 0;  // fitted h - b at board time fit_ref_s_
  double fit_ref_s_ = 0;
  double drift_ = 0;       // d
  bool fitted_ = false;
  double start_board_s_ = 0;  // board time of the last (re)start, for the acquisition phase

  // Start of a stretch of samples far later than predicted (reset detection).
  bool above_since_valid_ = false;
  double above_since_s_ = 0;
};

}  // namespace imu_board
