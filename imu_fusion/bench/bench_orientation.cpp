// ns per update of every portable orientation filter: 6D (gyro+acc) and 9D (gyro+acc+mag),
// float and double. Input: a real BROAD trial in the flat form (BENCH_BROAD_FLAT, written
// once by scripts/broad_to_flat; scripts/bench.sh does it), else a synthetic rotation.
// Samples are cycled so branches see real data (rest, motion, disturbances), not one row.
// The headline slice is the trial's first 8000 samples (the board at rest, then
// starting to move); moving/9D/... runs the same filters over 8000 samples of the
// trial's motion (from 4000 samples after the first one marked moving), where the
// rest detector and tilt hold give way to the correction paths.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "imu_fusion/orientation/broad_trial.h"
#include "imu_fusion/orientation/complementary.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/kalman_angle.h"
#include "imu_fusion/orientation/madgwick.h"
#include "imu_fusion/orientation/mahony.h"

namespace {

using namespace imu_fusion::orientation;

struct Input {
  std::string source;
  double rate_hz = 0;
  std::vector<double> gyr, acc, mag;  // N x 3
  std::size_t n = 0;
};

// Samples [start, start + n) of a trial.
Input slice(const BroadTrial& t, const std::string& source, std::size_t start, std::size_t n) {
  Input r;
  r.source = source;
  r.rate_hz = t.rate_hz;
  r.n = n;
  r.gyr.assign(t.gyr.begin() + 3 * start, t.gyr.begin() + 3 * (start + n));
  r.acc.assign(t.acc.begin() + 3 * start, t.acc.begin() + 3 * (start + n));
  r.mag.assign(t.mag.begin() + 3 * start, t.mag.begin() + 3 * (start + n));
  return r;
}

Input makeSynthetic() {
  // Slow coning rotation with gravity and a 49 uT field, 286 Hz like BROAD, 20 s.
  Input in;
  in.source = "synthetic";
  in.rate_hz = 286.0;
  in.n = 5720;
  for (std::size_t i = 0; i < in.n; ++i) {
    const double t = i / in.rate_hz;
    const double wx = 0.8 * std::sin(1.1 * t), wy = 0.6 * std::cos(0.7 * t), wz = 0.3;
    const double roll = 0.5 * std::sin(0.3 * t), pitch = 0.3 * std::cos(0.2 * t);
    in.gyr.insert(in.gyr.end(), {wx, wy, wz});
    in.acc.insert(in.acc.end(), {-9.81 * std::sin(pitch), 9.81 * std::sin(roll) * std::cos(pitch),
                                 9.81 * std::cos(roll) * std::cos(pitch)});
    in.mag.insert(in.mag.end(), {20.0 * std::cos(wz * t), -20.0 * std::sin(wz * t), -45.0});
  }
  return in;
}

// slot 0: the headline slice, 1: the moving one (the synthetic input for both without a
// trial, or when the trial has too little motion).
const Input& input(int slot = 0) {
  static const std::array<Input, 2> in = [] {
    const char* path = std::getenv("BENCH_BROAD_FLAT");
    if (path && *path) {
      BroadTrial t;
      std::string err;
      if (loadBroadFlat(path, &t, &err) && t.n > 0) {
        const std::string name = t.name.empty() ? std::string(path) : t.name;
        // A few thousand samples are enough to exercise every branch and stay in cache.
        const std::size_t n = t.n < 8000 ? t.n : 8000;
        std::size_t first_moving = 0;
        while (first_moving < t.movement.size() && t.movement[first_moving] == 0) ++first_moving;
        const std::size_t start = first_moving + 4000;
        const bool have_motion = first_moving < t.movement.size() && start + n <= t.n;
        return std::array<Input, 2>{slice(t, name, 0, n),
                                    have_motion ? slice(t, name + " moving", start, n) : makeSynthetic()};
      }
      std::fprintf(stderr, "bench_orientation: cannot read %s (%s), synthetic input\n", path, err.c_str());
    }
    return std::array<Input, 2>{makeSynthetic(), makeSynthetic()};
  }();
  return in[slot];
}

template <typename S>
struct Converted {
  std::vector<S> gyr, acc, mag;
  std::size_t n;
  S dt;
  explicit Converted(int slot) {
    const Input& in = input(slot);
    n = in.n;
    dt = S(1.0 / in.rate_hz);
    gyr.assign(in.gyr.begin(), in.gyr.end());
    acc.assign(in.acc.begin(), in.acc.end());
    mag.assign(in.mag.begin(), in.mag.end());
  }
};

template <typename S>
const Converted<S>& data(int slot) {
  static const Converted<S> c[2] = {Converted<S>(0), Converted<S>(1)};
  return c[slot];
}

template <class F, bool kWithMag, int kSlot = 0>
void BM_Filter(benchmark::State& state) {
  using S = typename F::Scalar;
  const Converted<S>& d = data<S>(kSlot);
  F filter;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = 3 * i;
    if (kWithMag) {
      filter.update(&d.gyr[k], &d.acc[k], &d.mag[k], d.dt);
    } else {
      filter.update(&d.gyr[k], &d.acc[k], d.dt);
    }
    benchmark::DoNotOptimize(filter.quaternion());
    if (++i == d.n) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(input(kSlot).source);
  // Sanity: a benchmark of a filter that diverged to NaN would be meaningless.
  const auto q = filter.quaternion();
  if (!std::isfinite(static_cast<double>(q.w))) state.SkipWithError("filter output not finite");
}

#define FILTER_BENCH(F)                                   \
  BENCHMARK_TEMPLATE(BM_Filter, F<double>, true)->Name("9D/" #F "/double"); \
  BENCHMARK_TEMPLATE(BM_Filter, F<float>, true)->Name("9D/" #F "/float");   \
  BENCHMARK_TEMPLATE(BM_Filter, F<double>, false)->Name("6D/" #F "/double"); \
  BENCHMARK_TEMPLATE(BM_Filter, F<float>, false)->Name("6D/" #F "/float");

FILTER_BENCH(Mahony)
FILTER_BENCH(Decoupled)
FILTER_BENCH(Madgwick)
FILTER_BENCH(Complementary)
FILTER_BENCH(KalmanAngle)

// The default filter and Mahony in motion (double, 9D).
BENCHMARK_TEMPLATE(BM_Filter, Mahony<double>, true, 1)->Name("moving/9D/Mahony/double");
BENCHMARK_TEMPLATE(BM_Filter, Decoupled<double>, true, 1)->Name("moving/9D/Decoupled/double");

}  // namespace

BENCHMARK_MAIN();
