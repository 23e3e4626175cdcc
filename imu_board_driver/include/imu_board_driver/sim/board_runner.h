// Runs a board engine in real time (or `speed` times faster) on a pty: every
// batch_period_s it generates all frames due by then (absolute-time schedule on the
// monotonic clock, so no drift however late a wake-up is), writes them in one go,
// reads and forwards the host's commands, and carries out disconnect faults.
#pragma once

#include <functional>
#include <string>

#include "imu_board_driver/sim/board_engine.h"
#include "imu_board_driver/sim/output_queue.h"
#include "imu_board_driver/sim/pty_link.h"

namespace imu_board {
namespace sim {

struct RunnerConfig {
  std::string port = "/tmp/imu_board_virtual";
  double speed = 1.0;             // board seconds per wall second
  double batch_period_s = 0.002;  // wall time between batches
  double max_run_s = 0.0;         // board time after which run() returns; 0: no limit
  bool exit_at_end = false;       // return once the engine is finished and the queue written
  size_t max_queue_bytes = 4u << 20;
};

struct RunnerHooks {
  std::function<bool()> should_stop;        // polled every batch
  std::function<void()> after_write;        // after every batch's write
  std::function<void(const std::string&)> info, warn;
};

class BoardRunner {
 public:
  BoardRunner(BoardEngine& board, const RunnerConfig& config);
  // Blocks until stopped; false with a message if the pty could not be made.
  bool run(const RunnerHooks& hooks, std::string& error);
  const LineCounters& lineCounters() const { return queue_.counters(); }
  double boardTime_s() const { return board_t_s_; }
  unsigned disconnects() const { return disconnects_; }

 private:
  BoardEngine& board_;
  RunnerConfig config_;
  OutputQueue queue_;
  PtyLink link_;
  double board_t_s_ = 0.0;
  unsigned disconnects_ = 0;
};

}  // namespace sim
}  // namespace imu_board
