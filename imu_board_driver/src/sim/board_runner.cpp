#include "imu_board_driver/sim/board_runner.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <poll.h>
#include <time.h>

namespace imu_board {
namespace sim {
namespace {
double monotonic_s() {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}
}  // namespace

BoardRunner::BoardRunner(BoardEngine& board, const RunnerConfig& config)
    : board_(board), config_(config), queue_(config.max_queue_bytes) {}

bool BoardRunner::run(const RunnerHooks& hooks, std::string& error) {
  if (!(config_.speed > 0.0) || !(config_.batch_period_s > 0.0)) {
    error = "speed and batch period must be positive";
    return false;
  }
  if (!link_.open(config_.port, error)) return false;
  if (hooks.info) hooks.info("virtual board on " + config_.port + " -> " + link_.slavePath());

  const std::vector<Fault>& faults = board_.faults().faults;
  size_t next_disconnect = 0;
  double down_until_s = -1.0;
  char rx[512];
  const double t0 = monotonic_s();
  uint64_t batch = 0;
  double ended_at = -1.0;

  while (!(hooks.should_stop && hooks.should_stop())) {
    const double now = monotonic_s();
    board_t_s_ = (now - t0) * config_.speed;

    // Disconnect faults: the pty and its symlink vanish, then come back.
    while (next_disconnect < faults.size() &&
           (faults[next_disconnect].kind != Fault::Kind::kDisconnect ||
            faults[next_disconnect].at_s <= board_t_s_)) {
      const Fault& f = faults[next_disconnect++];
      if (f.kind != Fault::Kind::kDisconnect) continue;
      board_.runUntil(f.at_s, queue_);  // frames before the cut still go out
      while (link_.isOpen() && !queue_.empty()) {
        ssize_t n = link_.writeSome(queue_.data(), queue_.size());
        if (n <= 0) break;
        queue_.consume(static_cast<size_t>(n));
      }
      link_.close();
      queue_.discard();
      board_.setLineDown(true);
      down_until_s = std::max(down_until_s, f.at_s + f.amount);
      ++disconnects_;
      if (hooks.warn) hooks.warn("fault: disconnect for " + std::to_string(f.amount) + " s");
    }
    if (down_until_s >= 0.0 && board_t_s_ >= down_until_s) {
      board_.runUntil(down_until_s, queue_);
      board_.setLineDown(false);
      down_until_s = -1.0;
      if (!link_.open(config_.port, error)) return false;
      if (hooks.info) hooks.info("reconnected: " + config_.port + " -> " + link_.slavePath());
    }

    board_.runUntil(board_t_s_, queue_);

    if (link_.isOpen()) {
      while (!queue_.empty()) {
        ssize_t n = link_.writeSome(queue_.data(), queue_.size() < 65536 ? queue_.size() : 65536);
        if (n <= 0) break;
        queue_.consume(static_cast<size_t>(n));
      }
      while (true) {
        ssize_t n = link_.readSome(rx, sizeof rx);
        if (n <= 0) break;
        board_.receive(rx, static_cast<size_t>(n));
      }
    }
    if (hooks.after_write) hooks.after_write();

    if (config_.max_run_s > 0.0 && board_t_s_ >= config_.max_run_s) break;
    if (config_.exit_at_end && board_.finished()) {
      if (ended_at < 0.0) ended_at = now;
      if (queue_.empty() || now - ended_at > 5.0) break;
    }

    // Absolute schedule: the next batch boundary after now.
    ++batch;
    double deadline = t0 + batch * config_.batch_period_s;
    double after = monotonic_s();
    if (deadline <= after) {
      batch = static_cast<uint64_t>(std::ceil((after - t0) / config_.batch_period_s));
      deadline = t0 + batch * config_.batch_period_s;
    }
    double wait = deadline - after;
    struct timespec timeout;
    timeout.tv_sec = static_cast<time_t>(wait);
    timeout.tv_nsec = static_cast<long>((wait - timeout.tv_sec) * 1e9);
    if (link_.isOpen()) {
      // wake early only for commands; a full pty is retried at the next batch
      struct pollfd pfd = {link_.masterFd(), POLLIN, 0};
      int r = ppoll(&pfd, 1, &timeout, nullptr);
      if (r > 0 && (pfd.revents & POLLIN)) {
        ssize_t n = link_.readSome(rx, sizeof rx);
        if (n > 0) board_.receive(rx, static_cast<size_t>(n));
        // then sleep out the rest of the period
        double left = deadline - monotonic_s();
        if (left > 0) {
          timeout.tv_sec = static_cast<time_t>(left);
          timeout.tv_nsec = static_cast<long>((left - timeout.tv_sec) * 1e9);
          nanosleep(&timeout, nullptr);
        }
      }
    } else {
      nanosleep(&timeout, nullptr);
    }
  }
  // Write what is left and give the driver up to a second to read it before the pty
  // goes (closing it throws away what the driver has not read yet).
  for (int i = 0; i < 500 && link_.isOpen() && (!queue_.empty() || link_.unread() > 0); ++i) {
    if (!queue_.empty()) {
      ssize_t n = link_.writeSome(queue_.data(), queue_.size());
      if (n > 0) queue_.consume(static_cast<size_t>(n));
    }
    struct timespec ts = {0, 2000000};
    nanosleep(&ts, nullptr);
  }
  if (link_.isOpen()) {  // and a moment to process the last frame before the hang-up
    struct timespec ts = {0, 300000000};
    nanosleep(&ts, nullptr);
  }
  link_.close();
  return true;
}

}  // namespace sim
}  // namespace imu_board
