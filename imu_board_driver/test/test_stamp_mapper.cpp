// Board clock -> host stamps: jitter rejection, drift, wrap, monotonicity, resets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "imu_board_driver/stamp_mapper.h"

using imu_board::StampMapper;

namespace {

// A simulated board sampling at 400 Hz: true (host clock) sample time t_k = k * dt;
// the board's clock runs (1 + board_ppm * 1e-6) times as fast and starts at ts0_us;
// each sample reaches the host after a random delay.
struct Simulation {
  double dt_s = 0.0025;
  double board_ppm = 0.0;
  double ts0_us = 1.0e6;
  double host_offset_s = 1000.0;  // host clock value at t = 0
  double max_delay_s = 0.020;
  uint32_t seed = 1;
};

struct Stats {
  double max_spacing_error_s = 0;  // |(stamp_k - stamp_k-1) - dt| after warm-up
  double max_abs_error_s = 0;      // |stamp_k - (true time + min delay)| after warm-up
  bool monotonic = true;
  uint64_t resets = 0;
  double drift_ppm = 0;
};

Stats run(const Simulation& sim, int samples, int warmup, StampMapper& mapper) {
  std::mt19937 rng(sim.seed);
  std::uniform_real_distribution<double> delay(0.0, sim.max_delay_s);
  Stats s;
  double last = -INFINITY;
  for (int k = 0; k < samples; ++k) {
    const double t = k * sim.dt_s;
    const double board_us = sim.ts0_us + t * (1.0 + sim.board_ppm * 1e-6) * 1e6;
    const uint32_t ts = static_cast<uint32_t>(static_cast<uint64_t>(std::floor(board_us)) & 0xFFFFFFFFu);
    const double host = sim.host_offset_s + t + delay(rng);
    const double stamp = mapper.map(ts, host);
    if (!(stamp > last)) s.monotonic = false;
    if (k > warmup) {
      s.max_spacing_error_s = std::max(s.max_spacing_error_s, std::fabs(stamp - last - sim.dt_s));
      s.max_abs_error_s = std::max(s.max_abs_error_s, std::fabs(stamp - (sim.host_offset_s + t)));
    }
    last = stamp;
  }
  s.resets = mapper.resetCount();
  s.drift_ppm = mapper.driftPpm();
  std::printf("  [stamps] %d samples, warm-up %d: max spacing error %.1f us, max error %.1f us, "
              "drift %.2f ppm (board %+.0f ppm)\n",
              samples, warmup, s.max_spacing_error_s * 1e6, s.max_abs_error_s * 1e6, s.drift_ppm,
              sim.board_ppm);
  return s;
}

}  // namespace

TEST(StampMapper, JitteredDelaysDoNotShowInSpacing) {
  Simulation sim;
  StampMapper mapper;
  const Stats s = run(sim, 400 * 60, 1, mapper);
  EXPECT_TRUE(s.monotonic);
  EXPECT_LT(s.max_spacing_error_s, 1e-4);  // from the second sample on
  EXPECT_EQ(s.resets, 0u);
  // After convergence the stamps sit on the lower envelope: within a millisecond of
  // the true sample time (the receive times scatter over 20 ms).
  StampMapper again;
  const Stats late = run(sim, 400 * 60, 400 * 5, again);
  EXPECT_LT(late.max_abs_error_s, 5e-4);
  EXPECT_LT(late.max_spacing_error_s, 5e-6);  // 1 us of it is the ts resolution
  EXPECT_NEAR(late.drift_ppm, 0.0, 5.0);
}

TEST(StampMapper, TracksDriftOf100Ppm) {
  for (double ppm : {100.0, -100.0}) {
    Simulation sim;
    sim.board_ppm = ppm;
    sim.seed = 5;
    StampMapper mapper;
    const Stats s = run(sim, 400 * 120, 400 * 10, mapper);
    const double expected = (1.0 / (1.0 + ppm * 1e-6) - 1.0) * 1e6;  // host per board
    EXPECT_NEAR(s.drift_ppm, expected, 5.0) << ppm;
    EXPECT_LT(s.max_abs_error_s, 5e-4) << ppm;
    EXPECT_LT(s.max_spacing_error_s, 5e-6) << ppm;
    EXPECT_TRUE(s.monotonic);
    EXPECT_EQ(s.resets, 0u);
  }
}

TEST(StampMapper, TsWrapAt2To32) {
  Simulation sim;
  sim.ts0_us = 4294967296.0 - 3.0e6;  // wraps after 3 s
  StampMapper mapper;
  const Stats s = run(sim, 400 * 20, 400 * 5, mapper);
  EXPECT_TRUE(s.monotonic);
  EXPECT_EQ(s.resets, 0u);
  EXPECT_LT(s.max_spacing_error_s, 1e-4);
  EXPECT_LT(s.max_abs_error_s, 1e-3);
  EXPECT_GT(mapper.boardTimeS(), 4294.967296);  // unwrapped past 2^32 us
}

TEST(StampMapper, LongSilenceAcrossSeveralWraps) {
  StampMapper mapper;
  double host = 500.0;
  uint64_t board_us = 1000000;
  double last = 0;
  for (int k = 0; k < 4000; ++k, board_us += 2500, host += 0.0025) last = mapper.map(uint32_t(board_us), host);
  // Unplugged for 3 hours (2.5 wraps of the 71.6 min counter), then the same board.
  board_us += uint64_t(3 * 3600) * 1000000;
  host += 3 * 3600;
  const double stamp = mapper.map(uint32_t(board_us), host);
  EXPECT_FALSE(mapper.lastWasReset());
  EXPECT_NEAR(stamp, host, 1e-3);
  EXPECT_GT(stamp, last);
  EXPECT_NEAR(mapper.boardTimeS(), board_us * 1e-6, 1e-6);
}

TEST(StampMapper, BoardResetIsDetectedAndStampsStayMonotonic) {
  StampMapper mapper;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> delay(0.0, 0.02);
  double last = 0;
  bool ok = true;
  for (int k = 0; k < 4000; ++k) {  // 10 s
    const double s = mapper.map(uint32_t(50000000 + 2500 * k), 100.0 + 0.0025 * k + delay(rng));
    ok &= s > last;
    last = s;
  }
  EXPECT_TRUE(ok);
  EXPECT_EQ(mapper.resetCount(), 0u);
  // The board restarts: ts from 0 again, 0.5 s later.
  double t0 = 100.0 + 0.0025 * 4000 + 0.5;
  double s = mapper.map(1000, t0 + delay(rng));
  EXPECT_TRUE(mapper.lastWasReset());
  EXPECT_EQ(mapper.resetCount(), 1u);
  EXPECT_GT(s, last);
  last = s;
  for (int k = 1; k < 4000; ++k) {
    s = mapper.map(uint32_t(1000 + 2500 * k), t0 + 0.0025 * k + delay(rng));
    ok &= s > last;
    last = s;
    EXPECT_FALSE(mapper.lastWasReset());
  }
  EXPECT_TRUE(ok);
  EXPECT_NEAR(s, t0 + 0.0025 * 3999, 1e-3);  // re-converged onto the new board clock
  // A huge forward jump of ts (1000 s while the host saw 2.5 ms) is a reset too.
  s = mapper.map(uint32_t(1000 + 2500 * 4000 + 1000000000u), t0 + 0.0025 * 4000);
  EXPECT_TRUE(mapper.lastWasReset());
  EXPECT_EQ(mapper.resetCount(), 2u);
  EXPECT_GT(s, last);
}

TEST(StampMapper, HostStallIsNotAReset) {
  StampMapper mapper;
  double last = 0;
  for (int k = 0; k < 4000; ++k) last = mapper.map(uint32_t(2500 * k), 10.0 + 0.0025 * k + 0.001);
  // The host process stalls for 1.5 s: the next 100 samples arrive together.
  for (int k = 4000; k < 4100; ++k) {
    const double s = mapper.map(uint32_t(2500 * k), 10.0 + 0.0025 * 4100 + 1.5);
    EXPECT_FALSE(mapper.lastWasReset());
    EXPECT_NEAR(s - last, 0.0025, 1e-4);  // stamps keep the board's spacing
    last = s;
  }
  EXPECT_EQ(mapper.resetCount(), 0u);
}

TEST(StampMapper, BurstyUsbDelivery) {
  // An FTDI-style USB serial adapter hands data over in 16 ms latency-timer chunks,
  // then the host scheduler adds 0-5 ms: delays are correlated, not independent.
  StampMapper mapper;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> sched(0.0, 0.005);
  const double dt = 0.0025;
  double last = 0, max_spacing_error = 0, max_error = 0;
  double chunk_end = 0, chunk_extra = 0;
  for (int k = 0; k < 400 * 60; ++k) {
    const double t = k * dt;
    if (t >= chunk_end) {
      chunk_end += 0.016;
      chunk_extra = sched(rng);
    }
    const double host = 50.0 + chunk_end + chunk_extra;
    const double stamp = mapper.map(uint32_t(7000000 + 2500 * k), host);
    ASSERT_GT(stamp, last);
    if (k > 400 * 10) {
      max_spacing_error = std::max(max_spacing_error, std::fabs(stamp - last - dt));
      max_error = std::max(max_error, std::fabs(stamp - (50.0 + t)));
    }
    last = stamp;
  }
  std::printf("  [stamps] bursty USB: max spacing error %.1f us, max error %.1f us\n",
              max_spacing_error * 1e6, max_error * 1e6);
  EXPECT_LT(max_spacing_error, 5e-6);
  EXPECT_LT(max_error, 2e-3);  // the smallest delay in a chunk is about 0.1 ms
  EXPECT_EQ(mapper.resetCount(), 0u);
}

// The driver opens a port that already holds a backlog (the board streamed before the
// driver started): the first samples arrive 375 ms late in one burst. The stamps must
// leave that delay behind within seconds, not over a minute.
TEST(StampMapper, StartupBacklogLeavesTheStampsQuickly) {
  StampMapper mapper;
  const double dt = 0.0025, backlog_s = 0.375, host0 = 500.0;
  const int backlog = static_cast<int>(backlog_s / dt);
  double last = -INFINITY, worst_after_5s = 0;
  for (int k = 0; k < 400 * 20; ++k) {
    const double t = k * dt;  // true sample time since the first sample
    // The first `backlog` samples are read together at host0 + backlog_s; later ones
    // arrive 0.5 ms after they are taken.
    const double host = k < backlog ? host0 + backlog_s : host0 + t + 0.0005;
    const double stamp = mapper.map(static_cast<uint32_t>(1000000 + k * 2500), host);
    ASSERT_GT(stamp, last);
    last = stamp;
    if (t > 5.0) worst_after_5s = std::max(worst_after_5s, std::fabs(stamp - (host0 + t)));
  }
  std::printf("  [stamps] worst error after 5 s with a 375 ms start-up backlog: %.2f ms\n",
              worst_after_5s * 1e3);
  EXPECT_LT(worst_after_5s, 0.0015);  // 0.5 ms of it is the line delay
}
