// ns per update of every portable orientation filter: 6D (gyro+acc) and 9D (gyro+acc+mag),
// float and double. Input: a real BROAD trial in the flat form (BENCH_BROAD_FLAT, written
// once by scripts/broad_to_flat; scripts/bench.sh does it), else a synthetic rotation.
// Samples are cycled so branches see real data (rest, motion, disturbances), not one row.
#include <benchmark/benchmark.h>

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

const Input& input() {
  static const Input in = [] {
    const char* path = std::getenv("BENCH_BROAD_FLAT");
    if (path && *path) {
      BroadTrial t;
      std::string err;
      if (loadBroadFlat(path, &t, &err) && t.n > 0) {
        Input r;
        r.source = t.name.empty() ? std::string(path) : t.name;
        r.rate_hz = t.rate_hz;
        // A few thousand samples are enough to exercise every branch and stay in cache.
        r.n = t.n < 8000 ? t.n : 8000;
        r.gyr.assign(t.gyr.begin(), t.gyr.begin() + 3 * r.n);
        r.acc.assign(t.acc.begin(), t.acc.begin() + 3 * r.n);
        r.mag.assign(t.mag.begin(), t.mag.begin() + 3 * r.n);
        return r;
      }
      std::fprintf(stderr, "bench_orientation: cannot read %s (%s), synthetic input\n", path, err.c_str());
    }
    return makeSynthetic();
  }();
  return in;
}

template <typename S>
struct Converted {
  std::vector<S> gyr, acc, mag;
  std::size_t n;
  S dt;
  Converted() {
    const Input& in = input();
    n = in.n;
    dt = S(1.0 / in.rate_hz);
    gyr.assign(in.gyr.begin(), in.gyr.end());
    acc.assign(in.acc.begin(), in.acc.end());
    mag.assign(in.mag.begin(), in.mag.end());
  }
};

template <typename S>
const Converted<S>& data() {
  static const Converted<S> c;
  return c;
}

template <class F, bool kWithMag>
void BM_Filter(benchmark::State& state) {
  using S = typename F::Scalar;
  const Converted<S>& d = data<S>();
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
  state.SetLabel(input().source);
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

}  // namespace

BENCHMARK_MAIN();
