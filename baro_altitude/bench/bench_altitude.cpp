// Google Benchmark of the altitude core: ns per barometer update (the output path),
// per GPS update and per IMU prediction, float and double, both blend modes.
//   bench_altitude --benchmark_out=bench_output/baro_altitude.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <cstdint>

#include "baro_altitude/altitude_estimator.h"

namespace {

using baro_altitude::AltitudeEstimator;
using baro_altitude::AltitudeEstimatorConfig;

template <typename Scalar>
AltitudeEstimator<Scalar> startedEstimator(baro_altitude::BlendMode mode, bool imu, int64_t& t_us) {
  AltitudeEstimatorConfig<Scalar> c;
  c.mode = mode;
  c.use_imu = imu;
  c.reference.averaging_time_s = Scalar(0.1);
  AltitudeEstimator<Scalar> est(c);
  t_us = 0;
  for (int i = 0; i < 20; ++i, t_us += 33333) {
    est.addPressure(t_us, Scalar(100000));
    if (i % 5 == 0) est.addGps(t_us, Scalar(110), Scalar(9), Scalar(1.2));
  }
  return est;
}

// A barometer sample: compensation, ISA altitude, barometer-only and fused Kalman updates.
template <typename Scalar>
void BM_BaroUpdate(benchmark::State& state) {
  int64_t t = 0;
  auto est = startedEstimator<Scalar>(static_cast<baro_altitude::BlendMode>(state.range(0)), false, t);
  Scalar p = Scalar(100000);
  unsigned rejected = 0;
  for (auto _ : state) {
    t += 33333;
    p = Scalar(200001) - p;  // alternate 100000 / 100001 Pa: stays valid forever
    rejected += est.addPressure(t, p) != baro_altitude::InputError::kNone;
  }
  benchmark::DoNotOptimize(est.solution());
  if (rejected) state.SkipWithError("pressure samples rejected: the benchmark would time the error path");
}

template <typename Scalar>
void BM_GpsUpdate(benchmark::State& state) {
  int64_t t = 0;
  auto est = startedEstimator<Scalar>(baro_altitude::BlendMode::kKalman, false, t);
  Scalar h = Scalar(110);
  unsigned rejected = 0;
  for (auto _ : state) {
    t += 200000;
    h = -h + Scalar(220.5);  // alternate around 110 m: every fix passes the gate
    rejected += est.addGps(t, h, Scalar(9), Scalar(1.2)) != baro_altitude::InputError::kNone;
  }
  if (rejected) state.SkipWithError("GPS fixes rejected");
}

template <typename Scalar>
void BM_ImuPredict(benchmark::State& state) {
  int64_t t = 0;
  auto est = startedEstimator<Scalar>(baro_altitude::BlendMode::kKalman, true, t);
  Scalar a = Scalar(0.1);
  unsigned rejected = 0;
  for (auto _ : state) {
    t += 2500;
    a = -a;
    rejected += est.addVerticalAcceleration(t, a) != baro_altitude::InputError::kNone;
  }
  if (rejected) state.SkipWithError("IMU samples rejected");
}

BENCHMARK_TEMPLATE(BM_BaroUpdate, double)->Arg(0)->ArgName("kalman");
BENCHMARK_TEMPLATE(BM_BaroUpdate, float)->Arg(0)->ArgName("kalman");
BENCHMARK_TEMPLATE(BM_BaroUpdate, double)->Arg(1)->ArgName("hdop_weighted");
BENCHMARK_TEMPLATE(BM_GpsUpdate, double);
BENCHMARK_TEMPLATE(BM_GpsUpdate, float);
BENCHMARK_TEMPLATE(BM_ImuPredict, double);
BENCHMARK_TEMPLATE(BM_ImuPredict, float);

}  // namespace

BENCHMARK_MAIN();
