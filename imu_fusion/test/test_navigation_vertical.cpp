// The navigation filter's vertical channel on flights whose barometer and GPS err the way
// real ones do: weather drift up to 3 hPa/h, a board warming 10 degC with a pressure
// coefficient nobody measured, a GPS vertical error correlated over minutes (several
// metres, first-order Gauss-Markov) and 0.2 s of GPS latency. The filter runs with its
// defaults (= config/navigation.yaml) and knows none of those figures: only the
// simulator's datum (to score in its frame), lever arms and declination.
#include "imu_fusion/navigation/navigator.h"
#include "test_navigation_flight_sim.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace nav = imu_fusion::navigation;
using nav::Vec3;
using nav_sim::Event;
using nav_sim::EventType;

namespace {

// ISA near the ground: 1 hPa is 8.4 m of altitude at 260 m.
constexpr double kMetresPerPa = 0.084;

/// A flight of about 4 minutes: take-off, climb, two circuits, a descent.
std::vector<nav_sim::Segment> flightWithDescent() {
  std::vector<nav_sim::Segment> s = nav_sim::defaultCircuit(2);
  s.push_back({15.0, 0.0, 0.0, -0.12});  // descent (~30 m)
  s.push_back({12.0, 0.0, 0.5 * M_PI / 12.0, 0.0});
  s.push_back({10.0, 0.0, 0.0, 0.0});
  return s;
}

/// What a seed draws: the weather, the warm-up's coefficient, the GPS's wander.
nav_sim::SimConfig hardVerticalConfig(unsigned seed) {
  std::mt19937 rng(1000 + seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto sign = [&]() { return u(rng) < 0.5 ? -1.0 : 1.0; };
  nav_sim::SimConfig c;
  c.seed = seed;
  c.rest_s = 20.0;
  c.baro_rate_hz = 25.0;
  // Weather: 1-3 hPa/h either way (a front), as altitude.
  const double hpa_per_h = sign() * (1.0 + 2.0 * u(rng));
  c.baro_drift_mps = -hpa_per_h * 100.0 * kMetresPerPa / 3600.0;
  // Warm-up: 10 degC from power-on (tau 2 min), 0.3-1.0 Pa/K either way (what is left
  // of a compensated sensor's temperature error; nobody measured it).
  const double pa_per_k = sign() * (0.3 + 0.7 * u(rng));
  c.baro_heating_m = -10.0 * pa_per_k * kMetresPerPa;
  c.baro_heating_tau_s = 120.0;
  // GPS vertical: 4 m correlated over 3 minutes, 0.8 m white; the receiver reports the
  // total as its sigma (VDOP x UERE). Horizontal as the other navigation tests.
  c.gps_gm_v_m = 4.0;
  c.gps_gm_tau_v_s = 180.0;
  c.gps_white_v_m = 0.8;
  c.gps_latency_s = 0.2;
  c.gps_velocity_vertical = false;  // NMEA: no vertical speed
  return c;
}

nav::NavigatorConfig shippedConfigFor(const nav_sim::SimConfig& s) {
  nav::NavigatorConfig c;  // defaults = config/navigation.yaml
  c.accel_lever_arm_m = s.accel_lever_arm_m;
  c.gps_antenna_lever_arm_m = s.gps_antenna_lever_arm_m;
  c.declination_rad = 0.1;
  c.datum_fixed = true;  // score in the simulator's frame
  c.datum_latitude_deg = s.datum_lat_deg;
  c.datum_longitude_deg = s.datum_lon_deg;
  c.datum_altitude_m = s.datum_alt_m;
  return c;
}

struct VerticalStats {
  double relative_rmse_m = 0.0;       ///< height above the take-off point
  double absolute_rmse_m = 0.0;       ///< up vs the truth
  double gps_rmse_m = 0.0;            ///< raw GPS vertical over the same time
  double baro_relative_rmse_m = 0.0;  ///< the barometer alone, levelled on the ground
  std::uint64_t baro_samples = 0, baro_gated = 0, baro_reacquired = 0;
  bool finite = true;
};

/// Scores from the take-off (end of the rest) to the end. Height above take-off: each
/// estimate minus its own value at the take-off instant.
VerticalStats runVertical(const nav_sim::FlightSim& sim, nav::Navigator& navr) {
  VerticalStats st;
  const double t_takeoff = sim.config().rest_s;
  bool have_ref = false;
  double z_ref_est = 0.0, z_ref_true = 0.0, baro_ref = 0.0, baro_last = 0.0;
  double baro_level_sum = 0.0;
  int baro_level_n = 0;
  double rel_sq = 0.0, abs_sq = 0.0, baro_sq = 0.0, gps_sq = 0.0;
  int n = 0, n_gps = 0;
  std::size_t gps_index = 0;
  for (const Event& e : sim.events()) {
    const nav_sim::Truth& tr = sim.truth()[e.truth_index];
    switch (e.type) {
      case EventType::kImu: navr.addImu(e.imu); break;
      case EventType::kMag: navr.addMag(e.mag); break;
      case EventType::kBaro:
        navr.addBaro(e.baro);
        baro_last = e.baro.altitude_msl_m - tr.p_m.z();  // the barometer's error
        // The last 5 s on the ground level the barometer.
        if (e.t_s < t_takeoff && e.t_s > t_takeoff - 5.0) {
          baro_level_sum += baro_last;
          ++baro_level_n;
        }
        break;
      case EventType::kGpsFix: {
        navr.addGpsFix(e.fix);
        const double gps_err = sim.gpsErrors()[gps_index++].z();
        if (e.t_s >= t_takeoff) {
          gps_sq += gps_err * gps_err;
          ++n_gps;
        }
        break;
      }
      case EventType::kGpsVel: navr.addGpsVelocity(e.vel); break;
    }
    if (e.type != EventType::kImu || !navr.running() || e.t_s < t_takeoff) continue;
    const nav::NavOutput o = navr.output(false);
    const double z = o.state.position_m.z();
    if (!std::isfinite(z)) st.finite = false;
    if (!have_ref) {
      have_ref = true;
      z_ref_est = z;
      z_ref_true = tr.p_m.z();
      baro_ref = baro_level_n > 0 ? baro_level_sum / baro_level_n : baro_last;
    }
    const double rel = (z - z_ref_est) - (tr.p_m.z() - z_ref_true);
    rel_sq += rel * rel;
    abs_sq += (z - tr.p_m.z()) * (z - tr.p_m.z());
    baro_sq += (baro_last - baro_ref) * (baro_last - baro_ref);
    ++n;
  }
  st.relative_rmse_m = std::sqrt(rel_sq / n);
  st.absolute_rmse_m = std::sqrt(abs_sq / n);
  st.baro_relative_rmse_m = std::sqrt(baro_sq / n);
  st.gps_rmse_m = std::sqrt(gps_sq / n_gps);
  const nav::InputCounters& c = navr.counters();
  for (int r = 0; r < nav::kInputResultCount; ++r) st.baro_samples += c.n[static_cast<int>(nav::Sensor::kBaro)][r];
  st.baro_gated = c.get(nav::Sensor::kBaro, nav::InputResult::kRejectedGate);
  st.baro_reacquired = c.get(nav::Sensor::kBaro, nav::InputResult::kResetBaroReacquired);
  return st;
}

void print(const char* what, unsigned seed, const VerticalStats& s) {
  std::printf("%s seed %u: above take-off %.2f m (baro levelled %.2f m); absolute %.2f m (raw GPS %.2f m); "
              "baro gated %llu of %llu, re-acquired %llu\n",
              what, seed, s.relative_rmse_m, s.baro_relative_rmse_m, s.absolute_rmse_m, s.gps_rmse_m,
              static_cast<unsigned long long>(s.baro_gated), static_cast<unsigned long long>(s.baro_samples),
              static_cast<unsigned long long>(s.baro_reacquired));
}

constexpr unsigned kSeeds[] = {1, 2, 3, 4, 5, 6};

}  // namespace

// Level from the GPS (no take-off altitude): the barometer used all flight, the height
// above take-off within 1 m RMS on every seed (or no worse than the barometer levelled
// on the ground, where its own drift is larger): the level is set after
// baro_level_time_s of fixes, so the GPS's correlated error swinging by metres in flight
// (seed 6: about 8 m) does not move the height. The absolute height is better than the
// raw GPS's on average; not on every seed: a level set from the first seconds carries
// the GPS's correlated error of then (seed 4: 2.8 m against the GPS's 1.9 m RMS over
// the flight). Averaging the level instead (next test) trades that for the height above
// take-off; a known take-off altitude (the test after) has both.
TEST(NavigationVertical, DriftingBaroAndWanderingGpsGiveABetterHeightThanEither) {
  double abs_sum = 0.0, gps_sum = 0.0, rel_sum = 0.0;
  int n = 0;
  for (unsigned seed : kSeeds) {
    const nav_sim::FlightSim sim(hardVerticalConfig(seed), flightWithDescent());
    nav::Navigator navr(shippedConfigFor(sim.config()));
    const VerticalStats s = runVertical(sim, navr);
    print("shipped", seed, s);
    EXPECT_TRUE(s.finite);
    EXPECT_LE(s.absolute_rmse_m, std::max(3.0, s.gps_rmse_m)) << "seed " << seed;  // the level's error, bounded
    EXPECT_LT(s.baro_gated, s.baro_samples / 100) << "seed " << seed;  // never gated out for long
    EXPECT_EQ(s.baro_reacquired, 0u) << "seed " << seed;
    EXPECT_TRUE(navr.levelSet()) << "seed " << seed;
    EXPECT_LE(s.relative_rmse_m, std::max(1.0, s.baro_relative_rmse_m)) << "seed " << seed;
    abs_sum += s.absolute_rmse_m;
    gps_sum += s.gps_rmse_m;
    rel_sum += s.relative_rmse_m;
    ++n;
  }
  std::printf("mean over %d seeds: above take-off %.2f m, absolute %.2f m, raw GPS %.2f m\n", n, rel_sum / n,
              abs_sum / n, gps_sum / n);
  EXPECT_LE(rel_sum / n, 1.0);
  EXPECT_LT(abs_sum, 0.7 * gps_sum);
}

// Without the level set (baro_level_time_s 0) the level keeps averaging the GPS: an
// absolute height never worse than the raw GPS's, but where the GPS's slow error swings
// in flight the height above take-off follows it.
TEST(NavigationVertical, LevelLeftToAverageFollowsTheGpsWander) {
  const nav_sim::FlightSim sim(hardVerticalConfig(6), flightWithDescent());
  nav::Navigator set(shippedConfigFor(sim.config()));
  const VerticalStats s = runVertical(sim, set);
  nav::NavigatorConfig c = shippedConfigFor(sim.config());
  c.baro_level_time_s = 0.0;
  nav::Navigator averaging(c);
  const VerticalStats a = runVertical(sim, averaging);
  print("level set", 6, s);
  print("level averaging", 6, a);
  EXPECT_TRUE(set.levelSet());
  EXPECT_FALSE(averaging.levelSet());
  EXPECT_GT(set.levelVarianceM2(), 0.0);  // gps/filtered's altitude still carries it
  EXPECT_EQ(averaging.levelVarianceM2(), 0.0);
  EXPECT_LT(2.0 * s.relative_rmse_m, a.relative_rmse_m);
  EXPECT_LE(a.absolute_rmse_m, a.gps_rmse_m);
}

// A known take-off altitude (the ellipsoidal height of the take-off point, as the node
// makes it from the MSL parameter and the geoid separation) brings the absolute level to
// the barometer's precision, whatever the first fix's correlated error.
TEST(NavigationVertical, KnownTakeoffAltitudeGivesTheAbsoluteLevelOfTheBarometer) {
  double known_sum = 0.0, unknown_sum = 0.0;
  for (unsigned seed : kSeeds) {
    const nav_sim::FlightSim sim(hardVerticalConfig(seed), flightWithDescent());
    nav::NavigatorConfig c = shippedConfigFor(sim.config());
    c.takeoff_altitude_m = sim.config().datum_alt_m + sim.truth().front().p_m.z();
    nav::Navigator known(c);
    const VerticalStats k = runVertical(sim, known);
    nav::Navigator unknown(shippedConfigFor(sim.config()));
    const VerticalStats u = runVertical(sim, unknown);
    print("take-off altitude known", seed, k);
    EXPECT_TRUE(known.takeoffLevelUsed());
    EXPECT_FALSE(unknown.takeoffLevelUsed());
    EXPECT_LE(k.absolute_rmse_m, 1.5) << "seed " << seed;
    EXPECT_LE(k.absolute_rmse_m, k.gps_rmse_m) << "seed " << seed;
    // Within 1 m, or no worse than the barometer levelled on the ground where its own
    // drift is larger than that (the GPS cannot tell minutes of drift from its wander).
    EXPECT_LE(k.relative_rmse_m, std::max(1.0, k.baro_relative_rmse_m)) << "seed " << seed;
    known_sum += k.absolute_rmse_m;
    unknown_sum += u.absolute_rmse_m;
  }
  EXPECT_LT(known_sum, unknown_sum);
}

// A step of the baro input (the baro node's reference moving, a pressure jump) is gated
// at first, then re-acquired after a run of rejections: counted, and the barometer keeps
// giving the height afterwards.
TEST(NavigationVertical, GatedBarometerIsReacquiredNotLostForGood) {
  nav_sim::SimConfig sc = hardVerticalConfig(1);
  sc.baro_step_m = 30.0;
  sc.baro_step_t_s = 100.0;
  const nav_sim::FlightSim sim(sc, flightWithDescent());
  nav::Navigator navr(shippedConfigFor(sim.config()));
  const VerticalStats s = runVertical(sim, navr);
  print("30 m baro step", 1, s);
  EXPECT_EQ(s.baro_reacquired, 1u);
  const nav::NavigatorConfig& c = navr.config();
  EXPECT_GE(s.baro_gated, static_cast<std::uint64_t>(c.baro_reacquire_after_rejections - 1));
  EXPECT_LT(s.baro_gated, 3u * c.baro_reacquire_after_rejections);
  EXPECT_LE(s.relative_rmse_m, 1.5);
  EXPECT_LE(s.absolute_rmse_m, s.gps_rmse_m);

  // Without re-acquisition the barometer is lost for the rest of the flight.
  nav::NavigatorConfig never = shippedConfigFor(sim.config());
  never.baro_reacquire_after_rejections = 0;
  nav::Navigator lost(never);
  const VerticalStats l = runVertical(sim, lost);
  print("30 m baro step, no re-acquisition", 1, l);
  EXPECT_EQ(l.baro_reacquired, 0u);
  EXPECT_GT(l.baro_gated, 10u * s.baro_gated);
}
