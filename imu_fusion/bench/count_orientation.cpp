// Instructions per update of the portable orientation filters, load-independent: runs
// one filter over the same BROAD slice as bench_orientation (or its synthetic input) in
// a loop that callgrind counts on its own:
//   valgrind --tool=callgrind --toggle-collect='*countLoop*' count_orientation decoupled 9D double FLAT N
// then callgrind's total Ir / N = instructions per update (imu_fusion/scripts/
// count_orientation.sh runs every combination). Outside valgrind it only runs the loop
// and prints the last quaternion (so that nothing is optimised away).
// COUNT_MOVING=1 counts over bench_orientation's moving slice instead (8000 samples from
// 4000 after the first sample marked moving).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

template <typename S>
struct Data {
  std::vector<S> gyr, acc, mag;
  std::size_t n = 0;
  S dt = S(0);
};

template <typename S>
Data<S> load(const char* path) {
  Data<S> d;
  BroadTrial t;
  std::string err;
  if (path && *path && loadBroadFlat(path, &t, &err) && t.n > 0) {
    d.n = t.n < 8000 ? t.n : 8000;  // the slice bench_orientation uses
    d.dt = S(1.0 / t.rate_hz);
    std::size_t start = 0;
    const char* moving = std::getenv("COUNT_MOVING");
    if (moving && std::strcmp(moving, "1") == 0) {
      std::size_t first = 0;
      while (first < t.movement.size() && t.movement[first] == 0) ++first;
      if (first < t.movement.size() && first + 4000 + d.n <= t.n) start = first + 4000;
      else std::fprintf(stderr, "count_orientation: no moving slice, the first samples\n");
    }
    d.gyr.assign(t.gyr.begin() + 3 * start, t.gyr.begin() + 3 * (start + d.n));
    d.acc.assign(t.acc.begin() + 3 * start, t.acc.begin() + 3 * (start + d.n));
    d.mag.assign(t.mag.begin() + 3 * start, t.mag.begin() + 3 * (start + d.n));
    return d;
  }
  if (path && *path) std::fprintf(stderr, "count_orientation: cannot read %s (%s), synthetic input\n", path, err.c_str());
  // bench_orientation's synthetic coning rotation.
  d.n = 5720;
  d.dt = S(1.0 / 286.0);
  for (std::size_t i = 0; i < d.n; ++i) {
    const double t = i / 286.0;
    const double wx = 0.8 * std::sin(1.1 * t), wy = 0.6 * std::cos(0.7 * t), wz = 0.3;
    const double roll = 0.5 * std::sin(0.3 * t), pitch = 0.3 * std::cos(0.2 * t);
    const double g[3] = {wx, wy, wz};
    const double a[3] = {-9.81 * std::sin(pitch), 9.81 * std::sin(roll) * std::cos(pitch),
                         9.81 * std::cos(roll) * std::cos(pitch)};
    const double m[3] = {20.0 * std::cos(wz * t), -20.0 * std::sin(wz * t), -45.0};
    for (int k = 0; k < 3; ++k) {
      d.gyr.push_back(S(g[k]));
      d.acc.push_back(S(a[k]));
      d.mag.push_back(S(m[k]));
    }
  }
  return d;
}

// The counted loop: exactly what bench_orientation times per iteration (one update and
// one quaternion()), samples cycled.
template <class F>
__attribute__((noinline)) double countLoop(F& f, const Data<typename F::Scalar>& d, bool with_mag,
                                           std::size_t total) {
  double sink = 0;
  std::size_t i = 0;
  for (std::size_t k = 0; k < total; ++k) {
    const std::size_t j = 3 * i;
    if (with_mag) f.update(&d.gyr[j], &d.acc[j], &d.mag[j], d.dt);
    else f.update(&d.gyr[j], &d.acc[j], d.dt);
    sink += static_cast<double>(f.quaternion().w);
    if (++i == d.n) i = 0;
  }
  return sink;
}

template <class F>
int run(const char* path, bool with_mag, std::size_t total) {
  const Data<typename F::Scalar> d = load<typename F::Scalar>(path);
  F f;
  const double sink = countLoop(f, d, with_mag, total);
  const auto q = f.quaternion();
  std::printf("%zu updates, last q = %.6f %.6f %.6f %.6f (sum w %.3f)\n", total,
              static_cast<double>(q.w), static_cast<double>(q.x), static_cast<double>(q.y),
              static_cast<double>(q.z), sink);
  return std::isfinite(static_cast<double>(q.w)) ? 0 : 1;
}

template <typename S>
int dispatch(const std::string& name, const char* path, bool with_mag, std::size_t total) {
  if (name == "mahony") return run<Mahony<S>>(path, with_mag, total);
  if (name == "decoupled") return run<Decoupled<S>>(path, with_mag, total);
  if (name == "madgwick") return run<Madgwick<S>>(path, with_mag, total);
  if (name == "complementary") return run<Complementary<S>>(path, with_mag, total);
  if (name == "kalman") return run<KalmanAngle<S>>(path, with_mag, total);
  std::fprintf(stderr, "count_orientation: unknown filter %s\n", name.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s FILTER 6D|9D float|double [FLAT_FILE] [N]\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const bool with_mag = std::strcmp(argv[2], "9D") == 0;
  const bool is_float = std::strcmp(argv[3], "float") == 0;
  const char* path = argc > 4 ? argv[4] : std::getenv("BENCH_BROAD_FLAT");
  const std::size_t total = argc > 5 ? std::strtoul(argv[5], nullptr, 10) : 16000;
  return is_float ? dispatch<float>(name, path, with_mag, total) : dispatch<double>(name, path, with_mag, total);
}
