// Speed of the virtual board's core (Google Benchmark; not a test): how much CPU one
// second of board time costs at 400 Hz and at 4 kHz, and one trajectory evaluation.
// Real time needs well under 1 s of CPU per board second.
#include <benchmark/benchmark.h>

#include "imu_board_driver/sim/simulated_board.h"

using namespace imu_board::sim;

static void BM_BoardSecond(benchmark::State& state) {
  SimulatedBoardConfig cfg;
  cfg.imu_rate_hz = static_cast<double>(state.range(0));
  cfg.loop = true;
  SimulatedBoard board(cfg);
  OutputQueue q;
  double t = 0.0;
  for (auto _ : state) {
    for (int batch = 0; batch < 500; ++batch) {  // 2 ms batches, as the runner does
      t += 0.002;
      board.runUntil(t, q);
      q.consume(q.size());
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(board.counters().ticks));
  state.counters["board_s_per_cpu_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BoardSecond)->Arg(400)->Arg(4000)->Unit(benchmark::kMillisecond);

static void BM_TrajectoryStateAt(benchmark::State& state) {
  FlightTrajectory traj{FlightConfig()};
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(traj.stateAt(t));
    t += 0.0025;
    if (t > traj.duration_s()) t = 0.0;
  }
}
BENCHMARK(BM_TrajectoryStateAt);

BENCHMARK_MAIN();
