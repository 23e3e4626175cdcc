// The altitude core on a simulated flight with known truth (flight_simulation.h).
#include <gtest/gtest.h>

#include <cstdio>

#include "estimator_runner.h"

using namespace baro_altitude_test;
using baro_altitude::AltitudeEstimatorConfig;
using baro_altitude::BlendMode;
using baro_altitude::Source;

namespace {
constexpr double kSettle_s = 60.0;  // let the bias estimate converge before scoring
}

TEST(AltitudeSimulation, FusedBeatsBarometerAndGps) {
  FlightSimulation sim;
  const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sim.config()));
  const double fused = rmse(r, false, kSettle_s), baro = rmse(r, true, kSettle_s);
  std::printf("RMSE after %.0f s: fused %.3f m, baro-only %.3f m, GPS-only %.3f m (%u fixes, %u gated)\n",
              kSettle_s, fused, baro, r.gps_rmse_m, r.gps_fixes, r.gps_rejected);
  EXPECT_EQ(r.rejected_inputs, 0u);
  EXPECT_LT(fused, baro);
  EXPECT_LT(fused, r.gps_rmse_m);
  EXPECT_LT(fused, 1.0);
  // The whole flight including the start transient is still better than the GPS.
  EXPECT_LT(rmse(r, false), r.gps_rmse_m);
  for (const auto& o : r.outputs) ASSERT_TRUE(std::isfinite(o.fused_m));
  EXPECT_EQ(r.outputs.back().source, Source::kBlend);
}

TEST(AltitudeSimulation, GpsAtOneHertzStillBeatsBoth) {
  SimConfig sc;
  sc.gps_rate_hz = 1.0;
  FlightSimulation sim(sc);
  const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sc));
  const double fused = rmse(r, false, kSettle_s), baro = rmse(r, true, kSettle_s);
  std::printf("1 Hz GPS: fused %.3f m, baro-only %.3f m, GPS-only %.3f m\n", fused, baro, r.gps_rmse_m);
  EXPECT_LT(fused, baro);
  EXPECT_LT(fused, r.gps_rmse_m);
}

TEST(AltitudeSimulation, LateGpsFixesAreComparedAtTheirOwnTime) {
  // Fixes delivered 0.3 s after their stamp, behind 7 barometer samples.
  SimConfig sc;
  FlightSimulation on_time(sc);
  sc.gps_delivery_delay_s = 0.3;
  FlightSimulation late(sc);
  const double a = rmse(runEstimator<double>(on_time, simConfigFor<double>(sc)), false, kSettle_s);
  const RunResult r = runEstimator<double>(late, simConfigFor<double>(sc));
  const double b = rmse(r, false, kSettle_s);
  std::printf("GPS 0.3 s late: fused RMSE %.3f m (on time %.3f m)\n", b, a);
  EXPECT_EQ(r.rejected_inputs, 0u);
  EXPECT_LT(b, 1.1 * a);
}

TEST(AltitudeSimulation, SixtySecondGpsOutageStaysWithinOneMetre) {
  SimConfig sc;
  sc.outage_start_s = 400.0;
  sc.outage_end_s = 460.0;
  FlightSimulation sim(sc);
  const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sc));
  const double worst = maxAbsError(r, sc.outage_start_s, sc.outage_end_s);
  std::printf("60 s GPS outage: worst |error| %.3f m\n", worst);
  EXPECT_LT(worst, 1.0);
  // It says so: barometer only once the GPS timeout has passed, blend again after.
  bool saw_baro_only = false;
  for (const auto& o : r.outputs)
    if (o.t_s > sc.outage_start_s + 5.0 && o.t_s < sc.outage_end_s) saw_baro_only |= o.source == Source::kBaroOnly;
  EXPECT_TRUE(saw_baro_only);
  EXPECT_EQ(r.outputs.back().source, Source::kBlend);
}

TEST(AltitudeSimulation, GatingRejectsFiftyMetreGpsJump) {
  SimConfig sc;
  sc.jump_start_s = 300.0;
  sc.jump_end_s = 305.0;  // 25 fixes at 5 Hz, 50 m high
  FlightSimulation sim(sc);
  const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sc));
  const double worst = maxAbsError(r, sc.jump_start_s, sc.jump_end_s + 5.0);
  std::printf("50 m GPS jump: %u fixes gated, worst |error| %.3f m\n", r.gps_rejected, worst);
  EXPECT_GE(r.gps_rejected, 25u);
  EXPECT_LT(worst, 1.5);

  // Without the gate (bound beyond reach) the same jump drags the altitude away.
  auto open = simConfigFor<double>(sc);
  open.kalman.gps_gate_chi2 = 1e12;
  const RunResult u = runEstimator<double>(sim, open);
  const double ungated = maxAbsError(u, sc.jump_start_s, sc.jump_end_s + 5.0);
  std::printf("same jump without the gate: worst |error| %.3f m\n", ungated);
  EXPECT_GT(ungated, 3.0 * worst);
}

TEST(AltitudeSimulation, WrongStartAltitudeIsCorrectedByGps) {
  // The "known" start altitude is 30 m off: the bias state takes it up, after the
  // first fixes are gated the re-acquisition accepts the GPS.
  FlightSimulation sim;
  auto cfg = simConfigFor<double>(sim.config());
  cfg.reference.reference_altitude_m = sim.config().start_altitude_m + 30.0;
  const RunResult r = runEstimator<double>(sim, cfg);
  const double late = rmse(r, false, 200.0);
  std::printf("start altitude 30 m off: fused RMSE after 200 s %.3f m\n", late);
  EXPECT_LT(late, 1.5);
}

TEST(AltitudeSimulation, TemperatureCompensationRemovesHeatingDrift) {
  SimConfig sc;
  sc.weather_pa_per_s = 0.0;  // isolate the heating
  FlightSimulation sim(sc);
  auto raw = simConfigFor<double>(sc);
  auto comp = raw;
  // The calibration coefficient is d(p_measured)/dT: the simulated sensor reads low when warm.
  comp.temperature_coeff_pa_per_k = -sc.heating_coeff_pa_per_k;
  comp.temperature_ref_c = 20.0;
  const double baro_raw = rmse(runEstimator<double>(sim, raw), true);
  const double baro_comp = rmse(runEstimator<double>(sim, comp), true);
  std::printf("baro-only RMSE: uncompensated %.3f m, compensated %.3f m\n", baro_raw, baro_comp);
  EXPECT_GT(baro_raw, 2.0);
  EXPECT_LT(baro_comp, 0.5);
}

TEST(AltitudeSimulation, ImuAccelerationImprovesVerticalSpeed) {
  FlightSimulation sim;
  auto cfg = simConfigFor<double>(sim.config());
  const double without = speedRmse(runEstimator<double>(sim, cfg), kSettle_s);
  cfg.use_imu = true;
  const RunResult r = runEstimator<double>(sim, cfg);
  const double with = speedRmse(r, kSettle_s);
  std::printf("vertical speed RMSE: without IMU %.3f m/s, with IMU %.3f m/s; altitude RMSE with IMU %.3f m\n",
              without, with, rmse(r, false, kSettle_s));
  EXPECT_LT(with, without);
  EXPECT_LT(rmse(r, false, kSettle_s), 1.0);
}

TEST(AltitudeSimulation, HdopWeightedModeIgnoresGpsAboveThreshold) {
  FlightSimulation sim;
  auto cfg = simConfigFor<double>(sim.config());
  cfg.mode = BlendMode::kHdopWeighted;
  cfg.hdop.hdop_threshold = 2.5;  // the bursts (HDOP 4) are ignored
  const RunResult r = runEstimator<double>(sim, cfg);
  unsigned burst_baro_only = 0, burst = 0, calm_blend = 0, calm = 0;
  for (const auto& o : r.outputs) {
    if (o.t_s < 10.0) continue;
    if (FlightSimulation::hdopAt(o.t_s) > 2.5 && o.t_s > 205.0 && o.t_s < 230.0) {
      ++burst;
      burst_baro_only += o.source == Source::kBaroOnly;
    } else if (o.t_s > 240.0 && o.t_s < 690.0) {
      ++calm;
      calm_blend += o.source == Source::kBlend;
    }
  }
  std::printf("hdop_weighted: fused RMSE %.3f m, baro-only %.3f m, GPS %.3f m\n", rmse(r, false, kSettle_s),
              rmse(r, true, kSettle_s), r.gps_rmse_m);
  EXPECT_EQ(burst_baro_only, burst);
  EXPECT_EQ(calm_blend, calm);
  // A fixed-weight mean of a drifting barometer and the GPS sits between the two
  // (the Kalman mode's bias state is what removes the drift).
  EXPECT_LT(rmse(r, false, kSettle_s), rmse(r, true, kSettle_s));
  EXPECT_GT(rmse(r, false, kSettle_s), rmse(runEstimator<double>(sim, simConfigFor<double>(sim.config())), false, kSettle_s));
}

TEST(AltitudeSimulation, FloatAgreesWithDouble) {
  FlightSimulation sim;
  const RunResult d = runEstimator<double>(sim, simConfigFor<double>(sim.config()));
  const RunResult f = runEstimator<float>(sim, simConfigFor<float>(sim.config()));
  ASSERT_EQ(d.outputs.size(), f.outputs.size());
  double worst = 0.0;
  for (size_t i = 0; i < d.outputs.size(); ++i)
    worst = std::fmax(worst, std::fabs(d.outputs[i].fused_m - f.outputs[i].fused_m));
  std::printf("float vs double: worst altitude difference %.4f m over %zu outputs\n", worst, d.outputs.size());
  EXPECT_LT(worst, 0.05);
}

// The virtual board's kind of flight (barometer 30 Hz with 0.25 m of noise and no
// drift, start altitude known; GPS 1 Hz with 2.5 m white error plus 0.8 m correlated
// over 60 s, reporting a conservative 3x sigma): the GPS joining the barometer must
// not cost accuracy. Before the bias was opened consistently (kalman_altitude.h,
// openBias) the first barometer sample after the first fix set the bias to its own
// noise for the rest of the flight: fused RMSE over 5-60 s 0.178 m against 0.102 m
// barometer-only (rms of 12 seeds), 1.3-2.8x worse on 9 of them.
TEST(AltitudeSimulation, GpsJoiningDoesNotMakeTheFusedWorseThanTheBarometer) {
  double fused_ss = 0.0, baro_ss = 0.0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SimConfig sc;
    sc.duration_s = 60.0;
    sc.baro_rate_hz = 30.0;
    sc.baro_noise_m = 0.25;
    sc.weather_pa_per_s = 0.0;
    sc.heating_coeff_pa_per_k = 0.0;
    sc.gps_rate_hz = 1.0;
    sc.uere_m = 1.7;  // x 1.5 VDOP/HDOP: 2.55 m white
    sc.gps_walk_m = 0.8;
    sc.gps_reported_sigma_factor = 3.0;
    sc.seed = seed;
    FlightSimulation sim(sc);
    const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sc));
    const double fused = rmse(r, false, 5.0), baro = rmse(r, true, 5.0);
    EXPECT_EQ(r.outputs.back().source, Source::kBlend) << "seed " << seed;
    EXPECT_LT(fused, 1.1 * baro) << "seed " << seed << ": fused " << fused << " m, baro-only " << baro << " m";
    fused_ss += fused * fused;
    baro_ss += baro * baro;
  }
  std::printf("GPS joining, 12 seeds, 5-60 s: fused RMSE %.3f m, baro-only %.3f m\n", std::sqrt(fused_ss / 12),
              std::sqrt(baro_ss / 12));
}

namespace {
// The sensors above (the virtual board's kind) for duration_s, weather trend in Pa/s.
SimConfig virtualBoardLike(double duration_s, double weather_pa_per_s, unsigned seed) {
  SimConfig sc;
  sc.duration_s = duration_s;
  sc.baro_rate_hz = 30.0;
  sc.baro_noise_m = 0.25;
  sc.weather_pa_per_s = weather_pa_per_s;
  sc.heating_coeff_pa_per_k = 0.0;
  sc.gps_rate_hz = 1.0;
  sc.uere_m = 1.7;
  sc.gps_walk_m = 0.8;
  sc.gps_reported_sigma_factor = 3.0;
  sc.seed = seed;
  return sc;
}
// The GPS correlated-error state as config/altitude.yaml sets it.
template <typename Scalar>
AltitudeEstimatorConfig<Scalar> withGpsErrorState(AltitudeEstimatorConfig<Scalar> c) {
  c.kalman.gps_error_tau_s = Scalar(120.0);
  c.kalman.gps_error_correlated_fraction = Scalar(0.1);
  return c;
}
}  // namespace

// The virtual board's whole 130 s flight (driftless barometer): taking the fixes
// as white, the bias rate the filter allows lets the GPS's 60 s wander in (fused
// 0.123 m against 0.103 m barometer-only, rms of 12 seeds, up to 1.49x on one);
// with the correlated-error state the fused stays on the barometer.
TEST(AltitudeSimulation, GpsErrorStateKeepsTheFusedOnADriftlessBarometer) {
  double white_ss = 0.0, gm_ss = 0.0, baro_ss = 0.0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const SimConfig sc = virtualBoardLike(130.0, 0.0, seed);
    FlightSimulation sim(sc);
    const RunResult w = runEstimator<double>(sim, simConfigFor<double>(sc));
    const RunResult g = runEstimator<double>(sim, withGpsErrorState(simConfigFor<double>(sc)));
    const double white = rmse(w, false, 5.0), gm = rmse(g, false, 5.0), baro = rmse(g, true, 5.0);
    EXPECT_EQ(g.outputs.back().source, Source::kBlend) << "seed " << seed;
    EXPECT_LT(gm, 1.1 * baro) << "seed " << seed << ": fused " << gm << " m, baro-only " << baro << " m";
    white_ss += white * white;
    gm_ss += gm * gm;
    baro_ss += baro * baro;
  }
  const double white = std::sqrt(white_ss / 12), gm = std::sqrt(gm_ss / 12), baro = std::sqrt(baro_ss / 12);
  std::printf("driftless barometer, 12 seeds, 5-130 s: fused %.3f m (fixes white: %.3f m), baro-only %.3f m\n", gm,
              white, baro);
  EXPECT_LT(gm, 1.03 * baro);
  EXPECT_LT(gm, 0.9 * white);

  // float (the MCU's) follows double with the state on, too.
  const SimConfig sc = virtualBoardLike(130.0, 0.0, 1);
  FlightSimulation sim(sc);
  const RunResult d = runEstimator<double>(sim, withGpsErrorState(simConfigFor<double>(sc)));
  const RunResult f = runEstimator<float>(sim, withGpsErrorState(simConfigFor<float>(sc)));
  ASSERT_EQ(d.outputs.size(), f.outputs.size());
  double worst = 0.0;
  for (size_t i = 0; i < d.outputs.size(); ++i)
    worst = std::fmax(worst, std::fabs(d.outputs[i].fused_m - f.outputs[i].fused_m));
  std::printf("with the GPS error state, float vs double: worst %.4f m\n", worst);
  EXPECT_LT(worst, 0.05);
}

// Same sensors, 10 minutes under a common weather trend (1 hPa/h: the barometer
// drifts 2.3 m): the blend must beat the barometer it corrects.
TEST(AltitudeSimulation, FusedBeatsBarometerUnderAnOrdinaryWeatherTrend) {
  SimConfig sc;
  sc.duration_s = 600.0;
  sc.baro_rate_hz = 30.0;
  sc.baro_noise_m = 0.25;
  sc.weather_pa_per_s = -100.0 / 3600.0;
  sc.heating_coeff_pa_per_k = 0.0;
  sc.gps_rate_hz = 1.0;
  sc.uere_m = 1.7;
  sc.gps_walk_m = 0.8;
  sc.gps_reported_sigma_factor = 3.0;
  FlightSimulation sim(sc);
  const RunResult r = runEstimator<double>(sim, simConfigFor<double>(sc));
  const double fused = rmse(r, false, 5.0), baro = rmse(r, true, 5.0);
  std::printf("1 hPa/h weather, 600 s: fused RMSE %.3f m, baro-only %.3f m, GPS %.3f m\n", fused, baro, r.gps_rmse_m);
  EXPECT_LT(fused, 0.8 * baro);
  EXPECT_LT(fused, r.gps_rmse_m);

  // With the GPS correlated-error state (config/altitude.yaml) the GPS still
  // corrects a trend that outlasts its time constant, over 12 seeds.
  double gm_ss = 0.0, baro_ss = 0.0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const SimConfig s12 = virtualBoardLike(600.0, -100.0 / 3600.0, seed);
    FlightSimulation sim12(s12);
    const RunResult g = runEstimator<double>(sim12, withGpsErrorState(simConfigFor<double>(s12)));
    const double gm = rmse(g, false, 5.0), b = rmse(g, true, 5.0);
    EXPECT_LT(gm, 0.9 * b) << "seed " << seed;  // seed 5: 0.84 (the fixes taken as white: 0.85)
    gm_ss += gm * gm;
    baro_ss += b * b;
  }
  const double gm = std::sqrt(gm_ss / 12), b12 = std::sqrt(baro_ss / 12);
  std::printf("same with the GPS error state, 12 seeds: fused %.3f m, baro-only %.3f m\n", gm, b12);
  EXPECT_LT(gm, 0.8 * b12);
}
