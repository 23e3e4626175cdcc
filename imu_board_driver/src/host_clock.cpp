#include "imu_board_driver/host_clock.h"

#include <time.h>

#include <cmath>

namespace imu_board {
namespace {

double readClock(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

double steadyNowS() { return readClock(CLOCK_MONOTONIC); }
double wallNowS() { return readClock(CLOCK_REALTIME); }

ClockReading readClocks() {
  ClockReading r;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double before = steadyNowS();
    r.wall_s = wallNowS();
    r.steady_s = steadyNowS();
    if (r.steady_s - before < 1e-3) break;
  }
  return r;
}

double WallClockStepDetector::update(const ClockReading& now) {
  double step = 0;
  if (have_last_) {
    const double difference = (now.wall_s - last_.wall_s) - (now.steady_s - last_.steady_s);
    if (std::fabs(difference) > threshold_s_) {
      step = difference;
      last_step_s_ = difference;
      ++steps_;
    }
  }
  last_ = now;
  have_last_ = true;
  return step;
}

}  // namespace imu_board
