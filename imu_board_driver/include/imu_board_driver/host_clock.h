// The host's two clocks, and a detector of steps of the wall clock.
//
// Stamps are host wall time (ROS time), which NTP or a person can step; elapsed-time
// checks (silence, rates, back-off) use the monotonic clock, which never steps. A step
// shows as the wall clock advancing by a different amount than the monotonic clock over
// the same interval; the stamp mapper must then start over (stamp_mapper.h), or it would
// hold every stamp just above the last one for as long as a backwards step.
#pragma once

#include <cstdint>

namespace imu_board {

// Seconds of the monotonic clock (CLOCK_MONOTONIC: never steps, arbitrary origin).
double steadyNowS();
// Seconds of the wall clock (CLOCK_REALTIME: since 1970, may step).
double wallNowS();

struct ClockReading {
  double wall_s = 0;
  double steady_s = 0;
};

// Both clocks read together. The pair is read again when the thread was interrupted
// between the two reads for longer than 1 ms, so that a preemption is not taken for a
// step.
ClockReading readClocks();

class WallClockStepDetector {
 public:
  // threshold_s: a difference between the two clocks' advances above this is a step.
  // NTP slews at most 500 ppm (0.05 ms per 100 ms read), so 0.1 s is far above any slew
  // and below what the stamp mapper would notice as a jump.
  explicit WallClockStepDetector(double threshold_s = 0.1) : threshold_s_(threshold_s) {}

  // Feeds a reading; returns the step (wall advance minus monotonic advance, s, negative
  // = backwards) when it exceeds the threshold since the previous reading, else 0.
  double update(const ClockReading& now);

  uint64_t steps() const { return steps_; }
  double lastStepS() const { return last_step_s_; }

 private:
  double threshold_s_;
  bool have_last_ = false;
  ClockReading last_;
  uint64_t steps_ = 0;
  double last_step_s_ = 0;
};

}  // namespace imu_board
