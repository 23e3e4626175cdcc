// baro_altitude's `altitude` with the shipped configuration (config/altitude.yaml) on
// flights whose sensors err as real ones do and whose figures the estimator is not told:
// weather drift of 1-3 hPa/h either way, a board warming 10 degC with a pressure
// coefficient of 0.3-1.0 Pa/K either way (temperature_coeff_pa_per_k stays 0: not
// measured), a GPS whose vertical error is 4 m correlated over 3 minutes plus 0.8 m
// white, reported as its total sigma, and 0.2 s of GPS latency.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "estimator_runner.h"

using namespace baro_altitude_test;
using baro_altitude::AltitudeEstimatorConfig;
using baro_altitude::ReferenceMode;

namespace {

constexpr double kTakeoff_s = 30.0;  // the profile's ground phase ends here

SimConfig hardVerticalSim(unsigned seed) {
  std::mt19937 rng(2000 + seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto sign = [&]() { return u(rng) < 0.5 ? -1.0 : 1.0; };
  SimConfig sc;
  sc.seed = seed;
  sc.duration_s = 300.0;  // ground, climb of 240 m, cruise with undulations
  sc.baro_rate_hz = 25.0;
  sc.baro_noise_m = 0.3;
  sc.weather_pa_per_s = sign() * (100.0 + 200.0 * u(rng)) / 3600.0;
  sc.heating_k = 10.0;
  sc.heating_tau_s = 120.0;
  sc.heating_coeff_pa_per_k = sign() * (0.3 + 0.7 * u(rng));
  sc.gps_rate_hz = 5.0;
  sc.uere_m = 0.8 / 1.5;  // white vertical sigma 0.8 m at HDOP 1 (VDOP = 1.5 HDOP)
  sc.gps_walk_m = 4.0;
  sc.gps_walk_tau_s = 180.0;
  sc.gps_reported_sigma_factor = std::sqrt(0.8 * 0.8 + 4.0 * 4.0) / 0.8;
  sc.gps_latency_s = 0.2;
  return sc;
}

// config/altitude.yaml as shipped (the keys that differ from the core's defaults).
AltitudeEstimatorConfig<double> shippedConfig() {
  AltitudeEstimatorConfig<double> c;
  c.reference.mode = ReferenceMode::kGps;
  c.reference.reference_altitude_m = 0.0;
  c.kalman.baro_stddev_m = 0.3;
  c.kalman.gps_error_tau_s = 300.0;
  c.kalman.gps_error_correlated_fraction = 0.9;
  return c;
}

struct Figures {
  double relative_m, baro_relative_m, absolute_m, gps_m;
};

// From take-off on: height above the take-off point (each output minus its own value at
// take-off), absolute MSL error, the barometer alone levelled on the ground, raw GPS.
Figures score(const FlightSimulation& sim, const RunResult& r) {
  const OutputSample* ref = nullptr;
  double rel = 0.0, baro = 0.0, abs = 0.0, gps = 0.0;
  unsigned n = 0, n_gps = 0;
  for (const auto& o : r.outputs) {
    if (o.t_s < kTakeoff_s) continue;
    if (!ref) ref = &o;
    const double dt = o.truth_m - ref->truth_m;
    rel += std::pow((o.fused_m - ref->fused_m) - dt, 2);
    baro += std::pow((o.baro_m - ref->baro_m) - dt, 2);
    abs += std::pow(o.fused_m - o.truth_m, 2);
    ++n;
  }
  for (const Event& e : sim.events()) {
    if (e.type != EventType::kGps || e.t_us * 1e-6 < kTakeoff_s) continue;
    gps += std::pow(e.value - sim.altitudeAt(e.t_us * 1e-6), 2);
    ++n_gps;
  }
  return {std::sqrt(rel / n), std::sqrt(baro / n), std::sqrt(abs / n), std::sqrt(gps / n_gps)};
}

constexpr unsigned kSeeds[] = {1, 2, 3, 4, 5, 6};

}  // namespace

// Height above take-off within 1 m RMS and the absolute level better than the raw GPS,
// on average over the seeds. Not on every seed: with reference_mode gps the level is the
// GPS's mean over the first fixes, and on seed 6 (a GPS error that wanders off by several
// metres after the start) it stays 1.2x the raw GPS's RMS and the height above take-off is
// 1.8 m (barometer levelled 1.0 m). A known take-off altitude (next test) removes that.
TEST(AltitudeVertical, ShippedConfigurationBeatsItsInputsOnAHardFlight) {
  double abs_sum = 0.0, gps_sum = 0.0, rel_sum = 0.0;
  int n = 0;
  for (unsigned seed : kSeeds) {
    const FlightSimulation sim(hardVerticalSim(seed));
    const RunResult r = runEstimator<double>(sim, shippedConfig());
    const Figures f = score(sim, r);
    std::printf("seed %u: above take-off %.2f m (baro levelled %.2f m); MSL %.2f m (raw GPS %.2f m); "
                "gated fixes %u\n", seed, f.relative_m, f.baro_relative_m, f.absolute_m, f.gps_m, r.gps_rejected);
    for (const auto& o : r.outputs) ASSERT_TRUE(std::isfinite(o.fused_m));
    EXPECT_EQ(r.gps_rejected, 0u) << "seed " << seed;
    abs_sum += f.absolute_m;
    gps_sum += f.gps_m;
    rel_sum += f.relative_m;
    ++n;
  }
  std::printf("mean over %d seeds: above take-off %.2f m, MSL %.2f m, raw GPS %.2f m\n", n, rel_sum / n, abs_sum / n,
              gps_sum / n);
  EXPECT_LE(rel_sum / n, 1.0);
  EXPECT_LT(abs_sum, 0.8 * gps_sum);
}

// A known take-off altitude (reference_mode known_altitude) gives the absolute level to
// the barometer's precision, and the height above take-off within 1 m on average.
TEST(AltitudeVertical, KnownTakeoffAltitudeGivesTheBarometersLevel) {
  double rel_sum = 0.0;
  int n = 0;
  for (unsigned seed : kSeeds) {
    const SimConfig sc = hardVerticalSim(seed);
    const FlightSimulation sim(sc);
    AltitudeEstimatorConfig<double> c = shippedConfig();
    c.reference.mode = ReferenceMode::kKnownAltitude;
    c.reference.reference_altitude_m = sc.start_altitude_m;
    const RunResult r = runEstimator<double>(sim, c);
    const Figures f = score(sim, r);
    std::printf("seed %u, take-off altitude known: above take-off %.2f m, MSL %.2f m (raw GPS %.2f m)\n", seed,
                f.relative_m, f.absolute_m, f.gps_m);
    EXPECT_LE(f.absolute_m, 1.5) << "seed " << seed;
    EXPECT_LE(f.absolute_m, f.gps_m) << "seed " << seed;
    rel_sum += f.relative_m;
    ++n;
  }
  EXPECT_LE(rel_sum / n, 1.0);
}
