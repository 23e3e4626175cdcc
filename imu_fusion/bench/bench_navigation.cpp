// Navigation filter cost: the error-state filter's strapdown predict (covariance at the
// default or a given covariance_rate_hz) and its GPS
// position (3 rows), baro altitude (1 row) and magnetometer yaw (1 row) updates, and the
// whole Navigator over a simulated flight (400 Hz IMU, 75 Hz mag, 30 Hz baro, 1 Hz GPS):
// ns per IMU sample of the full pipeline, i.e. the offline throughput.
#include <benchmark/benchmark.h>

#include <cmath>

#include "imu_fusion/navigation/error_state_filter.h"
#include "imu_fusion/navigation/navigator.h"
#include "../test/test_navigation_flight_sim.h"

namespace {

namespace nav = imu_fusion::navigation;
using nav::ErrorStateFilter;
using nav::kErrorStates;
using nav::Vec3;

ErrorStateFilter flyingFilter() {
  ErrorStateFilter f;
  nav::NominalState x;
  x.velocity_mps = Vec3(15.0, 2.0, 0.5);
  x.orientation = nav::Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitX()));
  nav::ErrorCovariance P = nav::ErrorCovariance::Identity() * 0.01;
  f.initialise(x, P);
  return f;
}

// Restores the starting filter every kRestore iterations so neither the covariance nor
// the state drifts over millions of iterations (timing paused, amortised).
constexpr int kRestore = 4096;

// ns per predict, averaged over the samples: the nominal state every sample, the
// covariance at `cov_rate_hz` (<= 0: every sample, as before covariance_rate_hz), so
// every Nth call also carries the Phi P Phi' + Q propagation.
void predictAt(benchmark::State& state, double cov_rate_hz) {
  ErrorStateFilter start = flyingFilter();
  start.setCovarianceInterval(cov_rate_hz > 0.0 ? 1.0 / cov_rate_hz : 0.0);
  ErrorStateFilter f = start;
  const Vec3 fb(0.3, -0.2, 9.9), wb(0.05, -0.02, 0.3);
  int k = 0;
  for (auto _ : state) {
    f.predict(fb, wb, 1.0 / 400.0);
    benchmark::DoNotOptimize(f);  // not covariance(): that would propagate every call
    if (++k == kRestore) { state.PauseTiming(); f = start; k = 0; state.ResumeTiming(); }
  }
  state.SetItemsProcessed(state.iterations());
}

// With the Navigator's default covariance_rate_hz (the headline figure).
void BM_Predict(benchmark::State& state) { predictAt(state, nav::NavigatorConfig().covariance_rate_hz); }
// Argument: covariance rate in Hz at 400 Hz IMU (400 = every sample).
void BM_PredictCovarianceRate(benchmark::State& state) { predictAt(state, static_cast<double>(state.range(0))); }

template <int M>
void runUpdate(benchmark::State& state, const Eigen::Matrix<double, M, kErrorStates>& H,
               const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, M>& R) {
  const ErrorStateFilter start = flyingFilter();
  ErrorStateFilter f = start;
  int k = 0;
  for (auto _ : state) {
    const nav::UpdateOutcome o = f.update<M>(y, H, R, 0.0);
    benchmark::DoNotOptimize(o);
    if (++k == kRestore) { state.PauseTiming(); f = start; k = 0; state.ResumeTiming(); }
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_UpdateGpsPosition(benchmark::State& state) {
  Eigen::Matrix<double, 3, kErrorStates> H = Eigen::Matrix<double, 3, kErrorStates>::Zero();
  H.block<3, 3>(0, ErrorStateFilter::kPos).setIdentity();
  H.block<3, 3>(0, ErrorStateFilter::kGpsBias).setIdentity();
  runUpdate<3>(state, H, Eigen::Vector3d(0.4, -0.3, 0.8), Eigen::Matrix3d::Identity() * 4.0);
}

void BM_UpdateBaro(benchmark::State& state) {
  Eigen::Matrix<double, 1, kErrorStates> H = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  H(0, ErrorStateFilter::kPos + 2) = 1.0;
  H(0, ErrorStateFilter::kBaroBias) = 1.0;
  runUpdate<1>(state, H, Eigen::Matrix<double, 1, 1>(0.2), Eigen::Matrix<double, 1, 1>(0.25));
}

void BM_UpdateMagYaw(benchmark::State& state) {
  Eigen::Matrix<double, 1, kErrorStates> H = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  H(0, ErrorStateFilter::kAtt + 2) = 1.0;
  runUpdate<1>(state, H, Eigen::Matrix<double, 1, 1>(0.01), Eigen::Matrix<double, 1, 1>(0.003));
}

// The whole Navigator (input checks, lever arms, gating, odom/map frames, naive
// integrator) over a simulated flight; items = IMU samples, so items/s over 400 is the
// multiple of real time.
void navigatorFlight(benchmark::State& state, const nav::NavigatorConfig& cfg) {
  static const nav_sim::FlightSim sim{nav_sim::SimConfig{}};
  std::size_t imu = 0;
  for (auto _ : state) {
    state.PauseTiming();
    nav::Navigator navr(cfg);
    state.ResumeTiming();
    for (const nav_sim::Event& e : sim.events()) {
      switch (e.type) {
        case nav_sim::EventType::kImu: navr.addImu(e.imu); ++imu; break;
        case nav_sim::EventType::kMag: navr.addMag(e.mag); break;
        case nav_sim::EventType::kBaro: navr.addBaro(e.baro); break;
        case nav_sim::EventType::kGpsFix: navr.addGpsFix(e.fix); break;
        case nav_sim::EventType::kGpsVel: navr.addGpsVelocity(e.vel); break;
      }
    }
    benchmark::DoNotOptimize(navr.output());
    if (!navr.running()) state.SkipWithError("navigator never reached the running phase");
  }
  state.SetItemsProcessed(static_cast<int64_t>(imu));
  state.counters["sim_duration_s"] = sim.duration();
}

void BM_NavigatorFlight(benchmark::State& state) { navigatorFlight(state, nav::NavigatorConfig()); }
// Argument: covariance_rate_hz (400 = every IMU sample).
void BM_NavigatorFlightCovarianceRate(benchmark::State& state) {
  nav::NavigatorConfig cfg;
  cfg.covariance_rate_hz = static_cast<double>(state.range(0));
  navigatorFlight(state, cfg);
}

BENCHMARK(BM_Predict);
BENCHMARK(BM_PredictCovarianceRate)->Arg(400)->Arg(200)->Arg(100)->Arg(50)->Arg(25);
BENCHMARK(BM_UpdateGpsPosition);
BENCHMARK(BM_UpdateBaro);
BENCHMARK(BM_UpdateMagYaw);
BENCHMARK(BM_NavigatorFlight)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NavigatorFlightCovarianceRate)->Arg(400)->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
