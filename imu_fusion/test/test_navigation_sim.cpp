// The navigation filter on simulated flights with truth: accuracy, consistency, bias
// convergence, GPS outage and return, outliers, bad inputs and time jumps.
#include "imu_fusion/navigation/navigator.h"
#include "test_navigation_flight_sim.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>

namespace nav = imu_fusion::navigation;
using nav::Quat;
using nav::Vec3;
using nav_sim::Event;
using nav_sim::EventType;

namespace {

nav::NavigatorConfig configFor(const nav_sim::SimConfig& s) {
  nav::NavigatorConfig c;
  c.accel_lever_arm_m = s.accel_lever_arm_m;
  c.gps_antenna_lever_arm_m = s.gps_antenna_lever_arm_m;
  c.declination_rad = 0.1;
  c.gravity_mps2 = s.gravity_mps2;
  c.gps_delay_s = s.gps_latency_s;
  c.gps_velocity_vertical = s.gps_velocity_vertical;
  // These tests isolate the filter's mechanics: it is told the simulator's GPS error
  // model (the shipped default assumes a mostly correlated vertical error of 3 m; this
  // simulator's is 2.4 m white + 1 m correlated). test_navigation_vertical runs the
  // shipped defaults on sensors they do not describe.
  c.process_noise.gps_bias_stddev_v_m = s.gps_gm_v_m;
  // The truth is expressed around the simulator's datum.
  c.datum_fixed = true;
  c.datum_latitude_deg = s.datum_lat_deg;
  c.datum_longitude_deg = s.datum_lon_deg;
  c.datum_altitude_m = s.datum_alt_m;
  return c;
}

struct RunStats {
  double t_init_s = -1.0;
  double pos_h_sq = 0.0, pos_3d_sq = 0.0, vel_sq = 0.0, naive_h_sq = 0.0;
  double roll_pitch_sq = 0.0, yaw_sq = 0.0;
  int n = 0;
  int nees_epochs = 0, nees_inside = 0, nees_below_upper = 0;
  double nees_sum = 0.0;
  double max_odom_step_excess_m = 0.0;  // |odom step| - |v| dt, worst case
  bool all_finite = true;
  nav::NavOutput last;
  double rmsePosH() const { return std::sqrt(pos_h_sq / n); }
  double rmsePos3d() const { return std::sqrt(pos_3d_sq / n); }
  double rmseVel() const { return std::sqrt(vel_sq / n); }
  double rmseNaiveH() const { return std::sqrt(naive_h_sq / n); }
  double rmseRollPitchDeg() const { return std::sqrt(roll_pitch_sq / n) * 180.0 / M_PI; }
  double rmseYawDeg() const { return std::sqrt(yaw_sq / n) * 180.0 / M_PI; }
};

/// Feed a simulation through the navigator. `filter_event` may drop or alter an event
/// (return false to drop). `on_imu` sees every IMU epoch after it was processed.
RunStats run(const nav_sim::FlightSim& sim, nav::Navigator& navr, double score_after_s,
             const std::function<bool(Event&)>& filter_event = nullptr,
             const std::function<void(const Event&, const nav::Navigator&)>& on_imu = nullptr) {
  RunStats st;
  const double nees_lo = boost::math::quantile(boost::math::chi_squared(6), 0.025);
  const double nees_hi = boost::math::quantile(boost::math::chi_squared(6), 0.975);
  bool have_prev_odom = false;
  Vec3 prev_odom = Vec3::Zero();
  for (Event e : sim.events()) {
    if (filter_event && !filter_event(e)) continue;
    const nav_sim::Truth& tr = sim.truth()[e.truth_index];
    switch (e.type) {
      case EventType::kImu: navr.addImu(e.imu); break;
      case EventType::kMag: navr.addMag(e.mag); break;
      case EventType::kBaro: navr.addBaro(e.baro); break;
      case EventType::kGpsFix: navr.addGpsFix(e.fix); break;
      case EventType::kGpsVel: navr.addGpsVelocity(e.vel); break;
    }
    if (!navr.running()) continue;
    if (st.t_init_s < 0.0) st.t_init_s = e.t_s;
    // Without forcing the covariance up to date at every sample (that would propagate it
    // at 400 Hz whatever covariance_rate_hz says); the NEES epochs below take it exact.
    const nav::NavOutput o = navr.output(/*sync_covariance=*/e.type == EventType::kGpsVel);
    st.last = o;
    if (!o.state.position_m.allFinite() || !o.state.velocity_mps.allFinite() || !o.covariance.allFinite() ||
        !o.odom_position_m.allFinite()) {
      st.all_finite = false;
    }
    if (e.type == EventType::kImu) {
      if (on_imu) on_imu(e, navr);
      if (have_prev_odom) {
        const double step = (o.odom_position_m - prev_odom).norm();
        const double expect = o.state.velocity_mps.norm() / sim.config().imu_rate_hz;
        st.max_odom_step_excess_m = std::max(st.max_odom_step_excess_m, step - expect);
      }
      prev_odom = o.odom_position_m;
      have_prev_odom = true;
    }
    if (e.t_s < score_after_s) continue;
    // Compare the state after all events of this instant: the IMU epoch is scored, the
    // GPS epochs feed the consistency check.
    const Vec3 dp = o.state.position_m - tr.p_m;
    const Vec3 dv = o.state.velocity_mps - tr.v_mps;
    if (e.type == EventType::kImu) {
      ++st.n;
      st.pos_h_sq += dp.head<2>().squaredNorm();
      st.pos_3d_sq += dp.squaredNorm();
      st.vel_sq += dv.squaredNorm();
      st.naive_h_sq += (o.naive_position_m - tr.p_m).head<2>().squaredNorm();
      const Vec3 dtheta_world = o.state.orientation.toRotationMatrix() * nav::quatLog(tr.q.conjugate() * o.state.orientation);
      st.roll_pitch_sq += 0.5 * dtheta_world.head<2>().squaredNorm();
      st.yaw_sq += dtheta_world.z() * dtheta_world.z();
    }
    if (e.type == EventType::kGpsVel) {  // after both GPS updates of the epoch
      Eigen::Matrix<double, 6, 1> err;
      err << dp, dv;
      const Eigen::Matrix<double, 6, 6> P = o.covariance.block<6, 6>(0, 0);
      const double nees = err.dot(P.ldlt().solve(err));
      ++st.nees_epochs;
      st.nees_sum += nees;
      if (nees >= nees_lo && nees <= nees_hi) ++st.nees_inside;
      if (nees <= nees_hi) ++st.nees_below_upper;
    }
  }
  return st;
}

/// The default flight is the same in most tests: generate it once (deterministic seed).
const nav_sim::FlightSim& defaultFlight() {
  static const nav_sim::FlightSim sim{nav_sim::SimConfig{}};
  return sim;
}

double gpsRmseH(const nav_sim::FlightSim& sim) {
  double s = 0.0;
  for (const Vec3& e : sim.gpsErrors()) s += e.head<2>().squaredNorm();
  return std::sqrt(s / sim.gpsErrors().size());
}

}  // namespace

TEST(NavigationSim, SimulatorIsCoordinated) {
  // Truth sanity: in a coordinated turn the specific force has no lateral component.
  nav_sim::SimConfig sc;
  sc.accel_noise_mps2 = 0.0;
  sc.accel_bias_mps2.setZero();
  const nav_sim::FlightSim sim(sc);
  double max_lateral = 0.0;
  for (const Event& e : sim.events()) {
    if (e.type == EventType::kImu) max_lateral = std::max(max_lateral, std::fabs(e.imu.accel_mps2.y()));
  }
  EXPECT_LT(max_lateral, 0.05);
  EXPECT_GT(sim.duration(), 190.0);
}

TEST(NavigationSim, NominalFlightAccuracyAndConsistency) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  const RunStats st = run(sim, navr, 20.0);
  const double gps_h = gpsRmseH(sim);
  std::printf("GPS horizontal RMSE %.2f m; fused horizontal %.2f m, 3D %.2f m; velocity %.3f m/s; "
              "naive horizontal %.1f m; roll/pitch %.2f deg, yaw %.2f deg\n",
              gps_h, st.rmsePosH(), st.rmsePos3d(), st.rmseVel(), st.rmseNaiveH(), st.rmseRollPitchDeg(), st.rmseYawDeg());
  std::printf("NEES(6) at %d GPS epochs: mean %.2f, inside 95%% bounds %.1f %%, below upper %.1f %%\n",
              st.nees_epochs, st.nees_sum / st.nees_epochs, 100.0 * st.nees_inside / st.nees_epochs,
              100.0 * st.nees_below_upper / st.nees_epochs);
  ASSERT_GT(st.n, 1000);
  EXPECT_TRUE(st.all_finite);
  EXPECT_NEAR(gps_h, 2.5, 0.4);
  EXPECT_LE(st.rmsePosH(), 1.5);
  EXPECT_LT(st.rmsePosH(), 0.7 * gps_h);
  EXPECT_LE(st.rmsePos3d(), 2.0);
  EXPECT_LE(st.rmseVel(), 0.3);
  EXPECT_LE(st.rmseRollPitchDeg(), 1.0);
  EXPECT_LE(st.rmseYawDeg(), 3.0);
  EXPECT_GT(st.rmseNaiveH(), 20.0 * st.rmsePosH());  // the thesis's baseline diverges
  EXPECT_GE(static_cast<double>(st.nees_inside) / st.nees_epochs, 0.95);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate), 0u);
}


TEST(NavigationSim, BiasEstimatesConverge) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  const RunStats st = run(sim, navr, 20.0);
  const Vec3 bg_err = st.last.state.gyro_bias_rps - sim.config().gyro_bias_rps;
  const Vec3 ba_err = st.last.state.accel_bias_mps2 - sim.config().accel_bias_mps2;
  std::printf("final gyro bias error %.3f %.3f %.3f deg/s, accel bias error %.3f %.3f %.3f m/s^2\n",
              bg_err.x() * 180 / M_PI, bg_err.y() * 180 / M_PI, bg_err.z() * 180 / M_PI, ba_err.x(), ba_err.y(), ba_err.z());
  // True biases are ~1 deg/s and ~0.3 m/s^2; the estimates must have found them.
  EXPECT_LT(bg_err.cwiseAbs().maxCoeff(), 0.05 * M_PI / 180);
  EXPECT_LT(ba_err.cwiseAbs().maxCoeff(), 0.04);
  // ...and the filter knows it: the bias sigmas shrank well below the initial ones.
  EXPECT_LT(std::sqrt(st.last.covariance(12, 12)), 0.1);
  EXPECT_LT(std::sqrt(st.last.covariance(14, 14)), 0.05);
}

TEST(NavigationSim, TenSecondGpsOutageThenSmoothReturn) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  const double t_out = 100.0, t_back = 110.0;
  double err_at_return = -1.0, trace_start = -1.0, trace_end = -1.0;
  double max_map_jump = 0.0, max_odom_excess = 0.0;
  bool have_prev = false;
  Vec3 prev_map = Vec3::Zero(), prev_odom = Vec3::Zero();
  auto drop = [&](Event& e) {
    return !((e.type == EventType::kGpsFix || e.type == EventType::kGpsVel) && e.t_s >= t_out && e.t_s < t_back);
  };
  auto watch = [&](const Event& e, const nav::Navigator& n) {
    const nav::NavOutput o = n.output(/*sync_covariance=*/false);  // at most 10 ms old
    const double trace = o.positionCovariance().trace();
    if (trace_start < 0.0 && e.t_s >= t_out) trace_start = trace;
    if (e.t_s < t_back) {
      trace_end = trace;
      err_at_return = (o.state.position_m - sim.truth()[e.truth_index].p_m).norm();
    }
    if (have_prev && e.t_s > t_back - 0.5 && e.t_s < t_back + 5.0) {
      const double dt = 1.0 / sim.config().imu_rate_hz;
      max_map_jump = std::max(max_map_jump, (o.state.position_m - prev_map).norm() - o.state.velocity_mps.norm() * dt);
      max_odom_excess = std::max(max_odom_excess, (o.odom_position_m - prev_odom).norm() - o.state.velocity_mps.norm() * dt);
    }
    prev_map = o.state.position_m;
    prev_odom = o.odom_position_m;
    have_prev = true;
  };
  const RunStats st = run(sim, navr, 20.0, drop, watch);
  std::printf("outage: position error after %.0f s without GPS %.2f m; sigma %.2f -> %.2f m; "
              "map jump on return %.3f m, odom %.4f m\n",
              t_back - t_out, err_at_return, std::sqrt(trace_start), std::sqrt(trace_end), max_map_jump, max_odom_excess);
  EXPECT_TRUE(st.all_finite);
  EXPECT_LE(err_at_return, 5.0);
  EXPECT_GT(trace_end, 2.0 * trace_start);                    // covariance grows while dead reckoning
  EXPECT_LT(err_at_return, 3.0 * std::sqrt(trace_end) + 1.0);  // ...and covers the drift
  EXPECT_LT(max_odom_excess, 0.01);                           // odom never jumps (REP 105)
  EXPECT_LT(st.max_odom_step_excess_m, 0.01);
  EXPECT_LE(st.rmsePosH(), 1.6);
}

/// Position error when the GPS returns after dropping fixes in [t_out, t_back).
struct OutageResult {
  RunStats st;
  double err_at_return_m = -1.0;
};
OutageResult runWithOutage(const nav_sim::FlightSim& sim, nav::Navigator& navr, double t_out, double t_back) {
  OutageResult r;
  auto drop = [&](Event& e) {
    return !((e.type == EventType::kGpsFix || e.type == EventType::kGpsVel) && e.t_s >= t_out && e.t_s < t_back);
  };
  auto watch = [&](const Event& e, const nav::Navigator& n) {
    if (e.t_s < t_back) r.err_at_return_m = (n.output().state.position_m - sim.truth()[e.truth_index].p_m).norm();
  };
  r.st = run(sim, navr, 20.0, drop, watch);
  return r;
}

// A receiver's fix describes an epoch 0.1-0.3 s before it arrives. At 18 m/s, 0.2 s is
// 3.6 m along the track: taken as current, the fix and the velocity pull the state back
// along the track and the estimate lags the aircraft. With ~gps_delay_s they are
// compared with the state of their epoch. The velocity is NMEA's (no vertical part).
TEST(NavigationSim, GpsLatencyOf200msIsCompensated) {
  nav_sim::SimConfig sc;
  sc.gps_latency_s = 0.2;
  sc.gps_velocity_vertical = false;
  const nav_sim::FlightSim sim(sc);

  nav::Navigator navr(configFor(sc));
  const RunStats st = run(sim, navr, 20.0);
  nav::Navigator navr_out(configFor(sc));
  const OutageResult out = runWithOutage(sim, navr_out, 100.0, 110.0);

  nav::NavigatorConfig uncompensated = configFor(sc);
  uncompensated.gps_delay_s = 0.0;
  nav::Navigator navr_unc(uncompensated);
  const RunStats st_unc = run(sim, navr_unc, 20.0);
  nav::Navigator navr_unc_out(uncompensated);
  const OutageResult out_unc = runWithOutage(sim, navr_unc_out, 100.0, 110.0);

  std::printf("GPS latency 0.2 s, compensated: horizontal %.2f m, 3-D %.2f m, velocity %.3f m/s, "
              "NEES inside %.1f %%, drift after 10 s outage %.2f m\n",
              st.rmsePosH(), st.rmsePos3d(), st.rmseVel(), 100.0 * st.nees_inside / st.nees_epochs, out.err_at_return_m);
  std::printf("GPS latency 0.2 s, taken as current: horizontal %.2f m, 3-D %.2f m, velocity %.3f m/s, "
              "NEES inside %.1f %%, drift %.2f m\n",
              st_unc.rmsePosH(), st_unc.rmsePos3d(), st_unc.rmseVel(), 100.0 * st_unc.nees_inside / st_unc.nees_epochs,
              out_unc.err_at_return_m);
  ASSERT_GT(st.n, 1000);
  EXPECT_TRUE(st.all_finite);
  EXPECT_LE(st.rmsePosH(), 1.5);
  EXPECT_LE(st.rmsePos3d(), 2.0);
  EXPECT_LE(st.rmseVel(), 0.3);
  EXPECT_LE(out.err_at_return_m, 5.0);
  EXPECT_GE(static_cast<double>(st.nees_inside) / st.nees_epochs, 0.95);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate), 0u);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kGpsVelocity, nav::InputResult::kRejectedGate), 0u);
  // The compensation is what makes the difference.
  EXPECT_LT(st.rmsePosH(), 0.8 * st_unc.rmsePosH());
  EXPECT_LT(st.rmseVel(), 0.8 * st_unc.rmseVel());
}

// NMEA gives no vertical speed and the bridge publishes 0: in a climb that zero must
// not be fused (it would fight the baro and gate the whole velocity update).
TEST(NavigationSim, HorizontalOnlyGpsVelocityIsNotGatedInClimbs) {
  nav_sim::SimConfig sc;
  sc.gps_velocity_vertical = false;
  const nav_sim::FlightSim sim(sc);
  nav::Navigator navr(configFor(sc));
  const RunStats st = run(sim, navr, 20.0);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kGpsVelocity, nav::InputResult::kRejectedGate), 0u);
  EXPECT_LE(st.rmseVel(), 0.3);
  EXPECT_LE(st.rmsePosH(), 1.5);
  // Fusing the zero as if it were measured: the climb gates velocity updates.
  nav::NavigatorConfig wrong = configFor(sc);
  wrong.gps_velocity_vertical = true;
  nav::Navigator navr_wrong(wrong);
  run(sim, navr_wrong, 20.0);
  EXPECT_GT(navr_wrong.counters().get(nav::Sensor::kGpsVelocity, nav::InputResult::kRejectedGate), 5u);
}

TEST(NavigationSim, GpsJumpOf100mIsRejected) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  double err_after = 0.0;
  int jumps = 0;
  auto jump = [&](Event& e) {
    if (e.type == EventType::kGpsFix && e.t_s > 120.0 && e.t_s < 123.5) {
      const Vec3 p = sim.datum().toEnu(e.fix.latitude_deg, e.fix.longitude_deg, e.fix.altitude_m) + Vec3(100.0, 0.0, 0.0);
      sim.datum().toGeodetic(p, &e.fix.latitude_deg, &e.fix.longitude_deg, &e.fix.altitude_m);
      ++jumps;
    }
    return true;
  };
  auto watch = [&](const Event& e, const nav::Navigator& n) {
    if (e.t_s > 120.0 && e.t_s < 125.0) {
      err_after = std::max(err_after, (n.output().state.position_m - sim.truth()[e.truth_index].p_m).norm());
    }
  };
  const RunStats st = run(sim, navr, 20.0, jump, watch);
  const auto rejected = navr.counters().get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate);
  std::printf("GPS jump: %d fixes moved by 100 m, %lu rejected by the gate, worst error %.2f m\n", jumps,
              static_cast<unsigned long>(rejected), err_after);
  EXPECT_EQ(jumps, 3);
  EXPECT_GE(rejected, 3u);
  EXPECT_LT(err_after, 3.0);
  EXPECT_TRUE(st.all_finite);
}

TEST(NavigationSim, PersistentGpsShiftIsReacquiredWithoutOdomJump) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  // From t = 120 s the GPS reports everything 100 m east (a datum switch, a multipath
  // lock): after `gps_reacquire_after_rejections` fixes the filter follows it; map
  // jumps, odom must not.
  auto shift = [&](Event& e) {
    if (e.type == EventType::kGpsFix && e.t_s > 120.0) {
      const Vec3 p = sim.datum().toEnu(e.fix.latitude_deg, e.fix.longitude_deg, e.fix.altitude_m) + Vec3(100.0, 0.0, 0.0);
      sim.datum().toGeodetic(p, &e.fix.latitude_deg, &e.fix.longitude_deg, &e.fix.altitude_m);
    }
    return true;
  };
  const RunStats st = run(sim, navr, 20.0, shift);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kGpsFix, nav::InputResult::kResetGpsReacquired), 1u)
      << "gated: " << navr.counters().get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate);
  const Vec3 final_err = st.last.state.position_m - sim.truth().back().p_m;
  EXPECT_NEAR(final_err.x(), 100.0, 5.0);   // follows the shifted GPS
  EXPECT_LT(st.max_odom_step_excess_m, 0.01);
}

TEST(NavigationSim, BadInputsAreRejectedWithReasonAndNeverPoisonTheState) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  auto corrupt = [&](Event& e) {
    ++k;
    if (e.t_s < 15.0) return true;
    switch (e.type) {
      case EventType::kImu:
        if (k % 997 == 0) e.imu.accel_mps2.y() = nan;
        if (k % 1499 == 0) e.imu.gyro_rps.z() = inf;
        if (k % 2003 == 0) e.imu.t_s = nan;
        break;
      case EventType::kGpsFix:
        if (k % 7 == 0) e.fix.latitude_deg = nan;
        if (k % 11 == 0) e.fix.covariance_enu_m2(1, 1) = inf;
        if (k % 13 == 0) e.fix.has_fix = false;
        break;
      case EventType::kGpsVel:
        if (k % 5 == 0) e.vel.velocity_enu_mps.x() = -inf;
        break;
      case EventType::kBaro:
        if (k % 17 == 0) e.baro.altitude_msl_m = nan;
        if (k % 19 == 0) e.baro.altitude_msl_m = 0.0;  // "pressure 0" -> absurd altitude, gated
        break;
      case EventType::kMag:
        if (k % 23 == 0) e.mag.field_t = Vec3::Zero();
        if (k % 29 == 0) e.mag.field_t.x() = nan;
        if (k % 31 == 0) e.mag.field_t *= 3.0;  // a magnet next to the sensor
        break;
    }
    return true;
  };
  // Duplicate IMU stamps (a reordered driver buffer) between the corrupt samples.
  std::vector<Event> events;
  for (const Event& e : sim.events()) {
    events.push_back(e);
    if (e.type == EventType::kImu && e.truth_index % 3001 == 0) events.push_back(e);
  }
  const RunStats st = run(sim, navr, 20.0, corrupt);
  const auto& c = navr.counters();
  using nav::InputResult;
  using nav::Sensor;
  EXPECT_TRUE(st.all_finite);
  EXPECT_GT(c.get(Sensor::kImu, InputResult::kRejectedNotFinite), 0u);
  EXPECT_GT(c.get(Sensor::kGpsFix, InputResult::kRejectedNotFinite), 0u);
  EXPECT_GT(c.get(Sensor::kGpsFix, InputResult::kRejectedNoFix), 0u);
  EXPECT_GT(c.get(Sensor::kGpsVelocity, InputResult::kRejectedNotFinite), 0u);
  EXPECT_GT(c.get(Sensor::kBaro, InputResult::kRejectedNotFinite), 0u);
  EXPECT_GT(c.get(Sensor::kBaro, InputResult::kRejectedGate), 0u);
  EXPECT_GT(c.get(Sensor::kMag, InputResult::kRejectedNotFinite), 0u);
  EXPECT_GT(c.get(Sensor::kMag, InputResult::kRejectedDisturbed), 0u);
  EXPECT_EQ(navr.resetCount(), 1u);  // only the constructor's
  EXPECT_LE(st.rmsePosH(), 1.6);
  EXPECT_LE(st.rmseVel(), 0.3);

  // Duplicated stamps are skipped, not integrated twice.
  nav::Navigator navr2(configFor(sim.config()));
  std::size_t dup = 0;
  for (const Event& e : events) {
    if (e.type != EventType::kImu) continue;
    if (navr2.addImu(e.imu) == InputResult::kRejectedOutOfOrder) ++dup;
  }
  EXPECT_GT(dup, 0u);
  EXPECT_EQ(dup, navr2.counters().get(Sensor::kImu, InputResult::kRejectedOutOfOrder));
}

TEST(NavigationSim, TimeJumpsBackwardResetAndGapsAreBridged) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  // A 0.4 s hole in the IMU stream at t = 90 s, then the whole flight replayed (as with
  // `rosbag play -l`): the stamps jump back by ~200 s.
  auto hole = [](Event& e) { return !(e.type == EventType::kImu && e.t_s > 90.0 && e.t_s < 90.4); };
  const RunStats first = run(sim, navr, 20.0, hole);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kImu, nav::InputResult::kGapBridged), 1u);
  EXPECT_TRUE(first.all_finite);
  EXPECT_LE(first.rmsePosH(), 1.6);
  const RunStats second = run(sim, navr, 20.0);
  EXPECT_EQ(navr.counters().get(nav::Sensor::kImu, nav::InputResult::kResetTimeJumpBack), 1u);
  EXPECT_EQ(navr.resetCount(), 2u);
  EXPECT_TRUE(second.all_finite);
  EXPECT_TRUE(navr.running());
  EXPECT_LE(second.rmsePosH(), 1.6);  // the second session is as good as the first
}

TEST(NavigationSim, HistoryStaysBoundedWhenStampsCrawl) {
  // A clock held still (stamps 1 ns apart, as a stamp mapper holding them above the last
  // one would give): the history's time horizon is never passed, its count bound holds.
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::Navigator navr(configFor(sim.config()));
  run(sim, navr, 20.0);
  ASSERT_TRUE(navr.running());
  nav::ImuSample s;
  s.accel_mps2 = nav::Vec3(0.0, 0.0, 9.80665);
  s.gyro_rps = nav::Vec3::Zero();
  double t = 1000.0;
  for (int i = 0; i < 3 * static_cast<int>(nav::Navigator::kMaxHistory); ++i) {
    s.t_s = t;
    t += 1e-9;
    navr.addImu(s);
  }
  EXPECT_LE(navr.historySize(), nav::Navigator::kMaxHistory);
  EXPECT_TRUE(navr.filter().state().position_m.allFinite());
}

TEST(NavigationSim, WithoutMagnetometerTheCourseOverGroundGivesHeading) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::NavigatorConfig cfg = configFor(sim.config());
  cfg.use_mag = false;  // the magnetometer sits next to the motor
  nav::Navigator navr(cfg);
  const RunStats st = run(sim, navr, 60.0);
  std::printf("no magnetometer: yaw RMSE %.2f deg, horizontal %.2f m, velocity %.3f m/s\n", st.rmseYawDeg(),
              st.rmsePosH(), st.rmseVel());
  EXPECT_GT(navr.counters().get(nav::Sensor::kGpsCourse, nav::InputResult::kAccepted), 100u);
  EXPECT_LE(st.rmseYawDeg(), 3.0);
  EXPECT_LE(st.rmsePosH(), 1.5);
  EXPECT_LE(st.rmseVel(), 0.3);
}

TEST(NavigationSim, DatumFromFirstFixAndGeodeticRoundTrip) {
  nav::LocalDatum d;
  EXPECT_FALSE(d.set(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  ASSERT_TRUE(d.set(50.0, 20.0, 300.0));
  // 0.001 deg of latitude is ~111 m north.
  const Vec3 p = d.toEnu(50.001, 20.0, 300.0);
  EXPECT_NEAR(p.y(), 111.2, 0.5);
  EXPECT_NEAR(p.x(), 0.0, 1e-6);
  double lat, lon, alt;
  d.toGeodetic(Vec3(123.0, -45.0, 6.0), &lat, &lon, &alt);
  EXPECT_NEAR((d.toEnu(lat, lon, alt) - Vec3(123.0, -45.0, 6.0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(d.normalGravityMps2(), 9.8107, 2e-3);
}

// ---- Covariance propagated over accumulated intervals (covariance_rate_hz) ----

namespace {

using nav::ErrorCovariance;
using nav::ErrorStateFilter;

/// A turning, accelerating body: specific force and rate change every sample.
Vec3 testForce(double t) { return Vec3(0.3 + std::sin(t), -0.2 + std::cos(2.0 * t), 9.9 + 0.5 * std::sin(5.0 * t)); }
Vec3 testRate(double t) { return Vec3(0.5 * std::sin(3.0 * t), 0.2, 0.3 * std::cos(t)); }

ErrorStateFilter testFilter(const nav::ProcessNoise& noise, double interval_s) {
  ErrorStateFilter f;
  f.setProcessNoise(noise);
  f.setCovarianceInterval(interval_s);
  nav::NominalState x;
  x.velocity_mps = Vec3(15.0, 2.0, 0.5);
  x.orientation = nav::Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitX()));
  x.gyro_bias_rps = Vec3(0.01, -0.02, 0.005);
  x.accel_bias_mps2 = Vec3(0.1, 0.05, -0.2);
  // A dense, well-conditioned covariance: every cross term takes part.
  Eigen::Matrix<double, nav::kErrorStates, nav::kErrorStates> A;
  for (int i = 0; i < nav::kErrorStates; ++i)
    for (int j = 0; j < nav::kErrorStates; ++j) A(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j);
  f.initialise(x, 0.01 * A * A.transpose() + 0.01 * ErrorCovariance::Identity());
  return f;
}

/// The first-order error-state transition of one predict, written out densely from the
/// equations (independent of the filter's sparse, accumulated form).
ErrorCovariance denseTransition(const ErrorStateFilter& f, const Vec3& f_meas, const Vec3& w_meas, double dt,
                                double gps_tau_s) {
  const nav::NominalState& x = f.state();
  const nav::Mat3 R = x.orientation.toRotationMatrix();
  const Vec3 fb = f_meas - x.accel_bias_mps2, wb = w_meas - x.gyro_bias_rps;
  ErrorCovariance F = ErrorCovariance::Identity();
  F.block<3, 3>(ErrorStateFilter::kPos, ErrorStateFilter::kVel) = nav::Mat3::Identity() * dt;
  F.block<3, 3>(ErrorStateFilter::kVel, ErrorStateFilter::kAtt) = -R * nav::skew(fb) * dt;
  F.block<3, 3>(ErrorStateFilter::kVel, ErrorStateFilter::kAccelBias) = -R * dt;
  F.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) = nav::quatExp(wb * dt).toRotationMatrix().transpose();
  F.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kGyroBias) = -nav::Mat3::Identity() * dt;
  F.block<3, 3>(ErrorStateFilter::kGpsBias, ErrorStateFilter::kGpsBias) = nav::Mat3::Identity() * std::exp(-dt / gps_tau_s);
  return F;
}

double relativeDifference(const ErrorCovariance& a, const ErrorCovariance& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

nav::ProcessNoise noNoise() {
  nav::ProcessNoise n;
  n.accel_noise_density_mps2_rthz = n.gyro_noise_density_rps_rthz = 0.0;
  n.accel_bias_random_walk_mps3_rthz = n.gyro_bias_random_walk_rps2_rthz = 0.0;
  n.baro_bias_random_walk_m_rthz = 0.0;
  n.gps_bias_stddev_h_m = n.gps_bias_stddev_v_m = 0.0;  // the GPS error still decays (tau 60 s)
  return n;
}

}  // namespace

// Without process noise, the accumulated transition is the per-sample propagation
// exactly: every 4th sample (100 Hz at 400 Hz) both equal F_k ... F_1 P F_1' ... F_k'
// computed densely, and the steps in between stay pending.
TEST(NavigationCovarianceRate, AccumulatedTransitionEqualsDensePerSamplePropagation) {
  const double dt = 1.0 / 400.0;
  const nav::ProcessNoise noise = noNoise();
  ErrorStateFilter every = testFilter(noise, 0.0), accumulated = testFilter(noise, 0.01);
  ErrorCovariance P_ref = every.covariance();
  double worst_every = 0.0, worst_accumulated = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    const double t = k * dt;
    const ErrorCovariance F = denseTransition(every, testForce(t), testRate(t), dt, noise.gps_bias_time_constant_s);
    P_ref = (F * P_ref * F.transpose()).eval();
    every.predict(testForce(t), testRate(t), dt);
    accumulated.predict(testForce(t), testRate(t), dt);
    ASSERT_EQ(every.pendingSteps(), 0);
    ASSERT_EQ(accumulated.pendingSteps(), k % 4) << "sample " << k;
    worst_every = std::max(worst_every, relativeDifference(every.covariance(), P_ref));
    if (k % 4 == 0) worst_accumulated = std::max(worst_accumulated, relativeDifference(accumulated.propagatedCovariance(), P_ref));
  }
  std::printf("covariance vs dense F P F' over 2000 samples: every sample %.1e, every 4th %.1e (relative)\n",
              worst_every, worst_accumulated);
  EXPECT_LT(worst_every, 1e-10);
  EXPECT_LT(worst_accumulated, 1e-10);
  // The nominal state is integrated at every sample either way.
  EXPECT_EQ((every.state().position_m - accumulated.state().position_m).norm(), 0.0);
}

// With the default noise, only where the noise enters differs (Q of the interval at its
// end): far below the covariance itself.
TEST(NavigationCovarianceRate, ProcessNoiseOverTheIntervalMatchesPerSampleNoise) {
  const double dt = 1.0 / 400.0;
  for (const double interval_s : {0.01, 0.04}) {
    ErrorStateFilter every = testFilter(nav::ProcessNoise(), 0.0), accumulated = testFilter(nav::ProcessNoise(), interval_s);
    for (int k = 1; k <= 4000; ++k) {
      every.predict(testForce(k * dt), testRate(k * dt), dt);
      accumulated.predict(testForce(k * dt), testRate(k * dt), dt);
    }
    double worst_diag = 0.0;
    for (int i = 0; i < nav::kErrorStates; ++i) {
      worst_diag = std::max(worst_diag, std::fabs(accumulated.covariance()(i, i) / every.covariance()(i, i) - 1.0));
    }
    std::printf("default noise, covariance every %.0f ms vs every sample after 10 s: worst diagonal %.1e (relative)\n",
                1e3 * interval_s, worst_diag);
    EXPECT_LT(worst_diag, 1e-4);
    EXPECT_LT(relativeDifference(accumulated.covariance(), every.covariance()), 1e-4);
  }
}

// Updates, seeds and reseeds act on the covariance of their own instant: mid-interval
// (3 of 4 steps pending) each gives the result of the per-sample filter, and leaves
// nothing pending.
TEST(NavigationCovarianceRate, EveryUpdateAndReseedSeesTheCovarianceOfItsInstant) {
  const double dt = 1.0 / 400.0;
  const nav::ProcessNoise noise = noNoise();
  ErrorStateFilter every = testFilter(noise, 0.0), accumulated = testFilter(noise, 0.01);
  int k = 0;
  auto step3 = [&]() {
    for (int i = 0; i < 3; ++i, ++k) {
      every.predict(testForce(k * dt), testRate(k * dt), dt);
      accumulated.predict(testForce(k * dt), testRate(k * dt), dt);
    }
    ASSERT_EQ(accumulated.pendingSteps(), 3);
  };
  auto same = [&](const char* what) {
    EXPECT_EQ(accumulated.pendingSteps(), 0) << what;
    EXPECT_LT(relativeDifference(accumulated.propagatedCovariance(), every.covariance()), 1e-10) << what;
    EXPECT_LT((accumulated.state().position_m - every.state().position_m).norm(), 1e-9) << what;
    EXPECT_LT((accumulated.state().velocity_mps - every.state().velocity_mps).norm(), 1e-9) << what;
  };
  // Baro (1 row): position-height and baro offset.
  Eigen::Matrix<double, 1, nav::kErrorStates> Hb = Eigen::Matrix<double, 1, nav::kErrorStates>::Zero();
  Hb(0, ErrorStateFilter::kPos + 2) = 1.0;
  Hb(0, ErrorStateFilter::kBaroBias) = 1.0;
  step3();
  const nav::UpdateOutcome ob_e = every.update<1>(Eigen::Matrix<double, 1, 1>(0.3), Hb, Eigen::Matrix<double, 1, 1>(0.04), 0.0);
  const nav::UpdateOutcome ob_a = accumulated.update<1>(Eigen::Matrix<double, 1, 1>(0.3), Hb, Eigen::Matrix<double, 1, 1>(0.04), 0.0);
  EXPECT_TRUE(ob_a.accepted);
  EXPECT_NEAR(ob_a.mahalanobis2, ob_e.mahalanobis2, 1e-9 * ob_e.mahalanobis2);
  same("baro update");
  // GPS position (3 rows), gated out: the covariance is still brought up to date.
  Eigen::Matrix<double, 3, nav::kErrorStates> Hg = Eigen::Matrix<double, 3, nav::kErrorStates>::Zero();
  Hg.block<3, 3>(0, ErrorStateFilter::kPos).setIdentity();
  Hg.block<3, 3>(0, ErrorStateFilter::kGpsBias).setIdentity();
  step3();
  const nav::UpdateOutcome og_a = accumulated.update<3>(Vec3(500.0, 0.0, 0.0), Hg, nav::Mat3::Identity(), 16.0);
  every.update<3>(Vec3(500.0, 0.0, 0.0), Hg, nav::Mat3::Identity(), 16.0);
  EXPECT_FALSE(og_a.accepted);
  same("gated GPS update");
  step3();
  every.seedBaroBias(1.5, 0.3);
  accumulated.seedBaroBias(1.5, 0.3);
  same("baro offset seed");
  step3();
  every.reseedPositionVelocity(Vec3(1.0, 2.0, 3.0), nav::Mat3::Identity() * 4.0, nullptr, nullptr);
  accumulated.reseedPositionVelocity(Vec3(1.0, 2.0, 3.0), nav::Mat3::Identity() * 4.0, nullptr, nullptr);
  same("GPS reseed");
  step3();
  every.bridgeGap(0.3);
  accumulated.bridgeGap(0.3);
  same("gap bridged");
  step3();
  (void)accumulated.covariance();  // reading it (a node publishing) propagates too
  same("covariance read");
}

// The whole Navigator at 100 Hz (default) and at every sample: same accuracy and
// consistency on the default flight (the accuracy tests above run at the default).
TEST(NavigationCovarianceRate, NavigatorAccuracyAtTheDefaultRateEqualsEverySample) {
  const nav_sim::FlightSim& sim = defaultFlight();
  nav::NavigatorConfig every_cfg = configFor(sim.config());
  every_cfg.covariance_rate_hz = 0.0;
  nav::Navigator every(every_cfg), deflt(configFor(sim.config()));
  ASSERT_DOUBLE_EQ(deflt.filter().covarianceInterval(), 0.01);
  const RunStats a = run(sim, every, 20.0), b = run(sim, deflt, 20.0);
  std::printf("covariance every sample / at %.0f Hz: horizontal %.4f / %.4f m, 3-D %.4f / %.4f m, velocity "
              "%.5f / %.5f m/s, NEES inside %.1f / %.1f %%\n",
              configFor(sim.config()).covariance_rate_hz, a.rmsePosH(), b.rmsePosH(), a.rmsePos3d(), b.rmsePos3d(),
              a.rmseVel(), b.rmseVel(), 100.0 * a.nees_inside / a.nees_epochs, 100.0 * b.nees_inside / b.nees_epochs);
  EXPECT_NEAR(b.rmsePosH(), a.rmsePosH(), 0.01 * a.rmsePosH());
  EXPECT_NEAR(b.rmsePos3d(), a.rmsePos3d(), 0.01 * a.rmsePos3d());
  EXPECT_NEAR(b.rmseVel(), a.rmseVel(), 0.01 * a.rmseVel());
  EXPECT_NEAR(b.nees_inside, a.nees_inside, 2);
}

// ---- Measurement update: Joseph form, reset on the attitude rows only ----

namespace {

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> randomMatrix(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Eigen::Matrix<double, Rows, Cols> m;
  for (int i = 0; i < Rows; ++i)
    for (int j = 0; j < Cols; ++j) m(i, j) = n(rng);
  return m;
}

/// Random symmetric positive definite covariance with mixed scales (1e-4 to 1e2 in
/// variance, as attitude, biases and position are), exactly symmetric.
ErrorCovariance randomCovariance(std::mt19937& rng) {
  const ErrorCovariance A = randomMatrix<nav::kErrorStates, nav::kErrorStates>(rng, 1.0);
  std::uniform_real_distribution<double> log_sd(-2.0, 1.0);
  Eigen::Matrix<double, nav::kErrorStates, 1> sd;
  for (int i = 0; i < nav::kErrorStates; ++i) sd(i) = std::pow(10.0, log_sd(rng));
  ErrorCovariance P = sd.asDiagonal() * (A * A.transpose() / nav::kErrorStates + 0.05 * ErrorCovariance::Identity()) *
                      sd.asDiagonal();
  return (0.5 * (P + P.transpose())).eval();
}

/// Measurement Jacobian: dense, or nonzero in a few random states only (as the real
/// ones: baro 2, magnetometer 3, GPS 6-12 of the 19).
template <int M>
Eigen::Matrix<double, M, nav::kErrorStates> randomJacobian(std::mt19937& rng, bool sparse) {
  Eigen::Matrix<double, M, nav::kErrorStates> H = randomMatrix<M, nav::kErrorStates>(rng, 1.0);
  if (!sparse) return H;
  std::uniform_int_distribution<int> n_cols(1, 6), col(0, nav::kErrorStates - 1);
  Eigen::Matrix<double, M, nav::kErrorStates> Hs = Eigen::Matrix<double, M, nav::kErrorStates>::Zero();
  for (int c = n_cols(rng); c > 0; --c) {
    const int j = col(rng);
    Hs.col(j) = H.col(j);
  }
  return Hs;
}

double maxRelative(const ErrorCovariance& a, const ErrorCovariance& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

/// Chains of `steps` updates from one random P with random H, R and a gain K that is
/// deliberately not the optimal one (each entry off by up to 30 %, plus noise):
/// josephUpdate against the expanded form P - K (H P) - (K (H P))' + K S K' with
/// S = H P H' + R, the same matrix algebraically for any K. Q is added after every step
/// so the covariance does not collapse. Returns the worst relative difference (max abs /
/// max abs of the expanded result); *symmetric: every result exactly symmetric;
/// *min_eig: the smallest eigenvalue relative to the largest, over all results.
template <int M>
double josephChainWorst(std::mt19937& rng, int steps, bool sparse, bool* symmetric, double* min_eig) {
  ErrorCovariance P = randomCovariance(rng), P_expanded = P;
  std::uniform_real_distribution<double> off(-0.3, 0.3);
  double worst = 0.0;
  *symmetric = true;
  *min_eig = 1.0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Matrix<double, M, nav::kErrorStates> H = randomJacobian<M>(rng, sparse);
    const Eigen::Matrix<double, M, M> B = randomMatrix<M, M>(rng, 0.3);
    const Eigen::Matrix<double, M, M> R = B * B.transpose() + 0.01 * Eigen::Matrix<double, M, M>::Identity();
    // The gain: optimal for the expanded chain's P, perturbed, used by both chains.
    const Eigen::Matrix<double, nav::kErrorStates, M> PHt = P_expanded * H.transpose();
    const Eigen::Matrix<double, M, M> S = H * PHt + R;
    Eigen::Matrix<double, nav::kErrorStates, M> K = PHt * S.inverse();
    for (int i = 0; i < nav::kErrorStates; ++i)
      for (int j = 0; j < M; ++j) K(i, j) = K(i, j) * (1.0 + off(rng)) + 0.01 * off(rng);
    const ErrorCovariance KHP = K * PHt.transpose();
    P_expanded = (P_expanded - KHP - KHP.transpose() + K * S * K.transpose()).eval();
    P_expanded = (0.5 * (P_expanded + P_expanded.transpose())).eval();
    nav::josephUpdate<M>(P, K, H, R);
    worst = std::max(worst, maxRelative(P, P_expanded));
    if (!(P.array() == P.transpose().array()).all()) *symmetric = false;
    const Eigen::SelfAdjointEigenSolver<ErrorCovariance> eig(P);
    *min_eig = std::min(*min_eig, eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff());
    const ErrorCovariance Q = 0.01 * P_expanded.diagonal().asDiagonal();
    P_expanded += Q;
    P += Q;
  }
  return worst;
}

}  // namespace

// The Joseph form is the covariance of the updated error for any gain (the expanded
// form's algebra), stays positive definite and comes out exactly symmetric, over long
// chains of updates.
TEST(NavigationUpdate, JosephFormHoldsForAnyGain) {
  std::mt19937 rng(20261215);
  for (const bool sparse : {false, true}) {
    bool sym1 = false, sym2 = false, sym3 = false;
    double e1 = 0.0, e2 = 0.0, e3 = 0.0;
    const double w1 = josephChainWorst<1>(rng, 1000, sparse, &sym1, &e1);
    const double w2 = josephChainWorst<2>(rng, 1000, sparse, &sym2, &e2);
    const double w3 = josephChainWorst<3>(rng, 1000, sparse, &sym3, &e3);
    std::printf("Joseph form vs expanded form, 1000 updates, %s H, any gain: M=1 %.1e, M=2 %.1e, M=3 %.1e "
                "(relative); smallest eigenvalue / largest %.1e\n",
                sparse ? "sparse" : "dense", w1, w2, w3, std::min(e1, std::min(e2, e3)));
    EXPECT_LT(w1, 1e-12);
    EXPECT_LT(w2, 1e-12);
    EXPECT_LT(w3, 1e-12);
    EXPECT_GT(std::min(e1, std::min(e2, e3)), 0.0) << "the Joseph form must keep P positive definite";
    EXPECT_TRUE(sym1 && sym2 && sym3) << "josephUpdate must leave P exactly symmetric";
  }
}

// With the optimal gain the Joseph form equals the short form (I - K H) P.
TEST(NavigationUpdate, JosephFormWithTheOptimalGainIsTheShortForm) {
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const ErrorCovariance P0 = randomCovariance(rng);
    const Eigen::Matrix<double, 3, nav::kErrorStates> H = randomJacobian<3>(rng, k % 2 == 1);
    const nav::Mat3 B = randomMatrix<3, 3>(rng, 0.3);
    const nav::Mat3 R = B * B.transpose() + 0.01 * nav::Mat3::Identity();
    const Eigen::Matrix<double, nav::kErrorStates, 3> K = P0 * H.transpose() * (H * P0 * H.transpose() + R).inverse();
    const ErrorCovariance short_form = (ErrorCovariance::Identity() - K * H) * P0;
    ErrorCovariance P = P0;
    nav::josephUpdate<3>(P, K, H, R);
    worst = std::max(worst, maxRelative(P, short_form));
  }
  std::printf("Joseph form vs (I - K H) P with the optimal gain, 200 random P: %.1e (relative)\n", worst);
  EXPECT_LT(worst, 1e-9);
}

// The reset after an injection, on the attitude rows and columns only, is the dense
// G P G' (G = I except I - skew(dtheta / 2)); every other entry is left bit for bit.
TEST(NavigationUpdate, AttitudeResetEqualsDenseAndTouchesOnlyTheAttitude) {
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const ErrorCovariance P = randomCovariance(rng);
    const Vec3 dtheta = randomMatrix<3, 1>(rng, k % 2 ? 0.01 : 0.3);
    ErrorCovariance G = ErrorCovariance::Identity();
    G.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) = nav::Mat3::Identity() - nav::skew(0.5 * dtheta);
    ErrorCovariance P_dense = G * P * G.transpose();
    P_dense = (0.5 * (P_dense + P_dense.transpose())).eval();
    ErrorCovariance P_fast = P;
    nav::resetAttitudeError(P_fast, dtheta);
    worst = std::max(worst, maxRelative(P_fast, P_dense));
    ASSERT_TRUE((P_fast.array() == P_fast.transpose().array()).all()) << "not exactly symmetric, step " << k;
    for (int i = 0; i < nav::kErrorStates; ++i)
      for (int j = 0; j < nav::kErrorStates; ++j) {
        const bool att = (i >= ErrorStateFilter::kAtt && i < ErrorStateFilter::kAtt + 3) ||
                         (j >= ErrorStateFilter::kAtt && j < ErrorStateFilter::kAtt + 3);
        if (!att) {
          ASSERT_EQ(P_fast(i, j), P(i, j)) << "entry " << i << "," << j << " changed, step " << k;
        }
      }
  }
  std::printf("attitude reset on 3 rows/columns vs dense G P G', 1000 random P: %.1e (relative)\n", worst);
  EXPECT_LT(worst, 1e-14);
}

// The filter's update as a whole (Joseph form, reset on the attitude rows) against the
// dense formulas written out here, at every one of
// 600 updates along a turning, accelerating trajectory: the navigator's own Jacobians
// (GPS position with lag and lever arm, GPS velocity 3 and 2 rows, baro, magnetometer,
// AHRS attitude) and random sparse ones, with predictions in between.
TEST(NavigationUpdate, FilterUpdateEqualsTheDenseFormulas) {
  const double dt = 1.0 / 400.0;
  ErrorStateFilter f = testFilter(nav::ProcessNoise(), 0.01);
  std::mt19937 rng(11);
  int step = 0;
  double worst_P = 0.0, worst_d2 = 0.0, worst_p = 0.0, worst_q = 0.0;
  int accepted = 0;
  auto check = [&](auto y, auto H, auto R) {
    constexpr int M = decltype(y)::RowsAtCompileTime;
    const ErrorCovariance P0 = f.covariance();
    const nav::NominalState x0 = f.state();
    // The dense formulas (the filter's code before it exploited the structure).
    const Eigen::Matrix<double, nav::kErrorStates, M> PHt = P0 * H.transpose();
    const Eigen::Matrix<double, M, M> S = H * PHt + R;
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
    const double d2 = y.dot(llt.solve(y));
    const Eigen::Matrix<double, nav::kErrorStates, M> K = llt.solve(PHt.transpose()).transpose();
    const Eigen::Matrix<double, nav::kErrorStates, 1> dx = K * y;
    const ErrorCovariance IKH = ErrorCovariance::Identity() - K * H;
    ErrorCovariance P_ref = IKH * P0 * IKH.transpose() + K * R * K.transpose();
    ErrorCovariance G = ErrorCovariance::Identity();
    G.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) =
        nav::Mat3::Identity() - nav::skew(0.5 * dx.template segment<3>(ErrorStateFilter::kAtt));
    P_ref = (G * P_ref * G.transpose()).eval();
    P_ref = (0.5 * (P_ref + P_ref.transpose())).eval();
    const nav::Quat q_ref = (x0.orientation * nav::quatExp(dx.template segment<3>(ErrorStateFilter::kAtt))).normalized();

    const nav::UpdateOutcome o = f.update<M>(y, H, R, 0.0);
    ASSERT_TRUE(o.accepted) << "update " << accepted;
    ++accepted;
    worst_d2 = std::max(worst_d2, std::fabs(o.mahalanobis2 / d2 - 1.0));
    worst_P = std::max(worst_P, maxRelative(f.propagatedCovariance(), P_ref));
    worst_p = std::max(worst_p, (f.state().position_m - (x0.position_m + dx.template segment<3>(ErrorStateFilter::kPos))).norm());
    worst_q = std::max(worst_q, f.state().orientation.angularDistance(q_ref));
    const ErrorCovariance& P = f.propagatedCovariance();
    ASSERT_TRUE((P.array() == P.transpose().array()).all()) << "not exactly symmetric after update " << accepted;
  };
  std::normal_distribution<double> small(0.0, 0.05);
  for (int u = 0; u < 600; ++u) {
    for (int i = 0; i < 3; ++i, ++step) f.predict(testForce(step * dt), testRate(step * dt), dt);
    const nav::Mat3 Rb = f.state().orientation.toRotationMatrix();
    const Vec3 y3(small(rng), small(rng), small(rng));
    using H3 = Eigen::Matrix<double, 3, nav::kErrorStates>;
    using H1 = Eigen::Matrix<double, 1, nav::kErrorStates>;
    switch (u % 7) {
      case 0: {  // GPS position, 50 ms lag, lever arm
        H3 H = H3::Zero();
        H.block<3, 3>(0, ErrorStateFilter::kPos).setIdentity();
        H.block<3, 3>(0, ErrorStateFilter::kVel) = -0.05 * nav::Mat3::Identity();
        H.block<3, 3>(0, ErrorStateFilter::kGpsBias).setIdentity();
        H.block<3, 3>(0, ErrorStateFilter::kAtt) = -Rb * nav::skew(Vec3(0.3, 0.0, 0.1));
        check(y3, H, nav::Mat3(Eigen::Vector3d(0.25, 0.25, 0.8).asDiagonal()));
        break;
      }
      case 1: {  // GPS velocity, 3 and 2 rows
        H3 H = H3::Zero();
        H.block<3, 3>(0, ErrorStateFilter::kVel).setIdentity();
        H.block<3, 3>(0, ErrorStateFilter::kAtt) = 0.05 * nav::skew(Rb * testForce(step * dt)) * Rb;
        H.block<3, 3>(0, ErrorStateFilter::kAccelBias) = 0.05 * Rb;
        if (u % 2) check(y3, H, nav::Mat3(nav::Mat3::Identity() * 0.01));
        else check(Eigen::Vector2d(y3.head<2>()), Eigen::Matrix<double, 2, nav::kErrorStates>(H.topRows<2>()),
                   Eigen::Matrix2d(Eigen::Matrix2d::Identity() * 0.01));
        break;
      }
      case 2: {  // baro
        H1 H = H1::Zero();
        H(0, ErrorStateFilter::kPos + 2) = 1.0;
        H(0, ErrorStateFilter::kBaroBias) = 1.0;
        check(Eigen::Matrix<double, 1, 1>(y3.x()), H, Eigen::Matrix<double, 1, 1>(0.04));
        break;
      }
      case 3: {  // magnetometer heading (tilt-dependent Jacobian)
        H1 H = H1::Zero();
        H.block<1, 3>(0, ErrorStateFilter::kAtt) = Eigen::RowVector3d(0.1, -0.2, 1.0) * Rb;
        check(Eigen::Matrix<double, 1, 1>(0.1 * y3.x()), H, Eigen::Matrix<double, 1, 1>(0.003));
        break;
      }
      case 4: {  // AHRS attitude
        H3 H = H3::Zero();
        H.block<3, 3>(0, ErrorStateFilter::kAtt).setIdentity();
        check(Vec3(0.1 * y3), H, nav::Mat3(nav::Mat3::Identity() * 1e-3));
        break;
      }
      case 5: {  // random sparse, 1 row
        H1 H = randomJacobian<1>(rng, true);
        if (H.isZero()) H(0, 0) = 1.0;
        check(Eigen::Matrix<double, 1, 1>(y3.x()), H, Eigen::Matrix<double, 1, 1>(0.1));
        break;
      }
      default: {  // random dense, 3 rows
        check(y3, randomJacobian<3>(rng, false), nav::Mat3(nav::Mat3::Identity() * 0.1));
        break;
      }
    }
    if (HasFatalFailure()) return;
  }
  std::printf("filter update vs the dense formulas, %d updates: covariance %.1e (relative), y'S^-1y %.1e, "
              "position %.1e m, attitude %.1e rad\n",
              accepted, worst_P, worst_d2, worst_p, worst_q);
  EXPECT_LT(worst_P, 1e-12);
  EXPECT_LT(worst_d2, 1e-12);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_q, 1e-12);
}


int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// ---------------------------------------------------------------------------------------
// accel/filtered: the gravity-free body acceleration and its covariance.

namespace {

/// The truth's acceleration of the body origin in the body frame at truth index k.
Vec3 truthAccelBody(const nav_sim::FlightSim& sim, std::size_t k) {
  const auto& tr = sim.truth();
  const double dt = tr[k + 1].t_s - tr[k - 1].t_s;
  return tr[k].q.conjugate() * ((tr[k + 1].v_mps - tr[k - 1].v_mps) / dt);
}

}  // namespace

TEST(NavigationAcceleration, MatchesTheTruthAndItsCovarianceIsConsistent) {
  const nav_sim::FlightSim& sim = defaultFlight();
  const nav::NavigatorConfig cfg = configFor(sim.config());
  nav::Navigator navr(cfg);
  const double rate = sim.config().imu_rate_hz;
  double err_sq = 0.0, raw_err_sq = 0.0, nees_sum = 0.0;
  int n = 0;
  bool finite = true;
  run(sim, navr, 0.0, nullptr, [&](const Event& e, const nav::Navigator& nv) {
    if (e.t_s < 20.0 || e.truth_index + 1 >= sim.truth().size()) return;
    const nav::NavOutput o = nv.output();
    const Vec3 a = o.linearAccelerationBody();
    const double noise_var = cfg.process_noise.accel_noise_density_mps2_rthz *
                             cfg.process_noise.accel_noise_density_mps2_rthz / o.imu_dt_s;
    const nav::Mat3 C = o.linearAccelerationCovariance(noise_var);
    finite = finite && a.allFinite() && C.allFinite();
    const Vec3 d = a - truthAccelBody(sim, e.truth_index);
    // The same sample with only gravity removed (no bias): what the bias estimate buys.
    const Vec3 raw = e.imu.accel_mps2 + o.state.orientation.conjugate() * Vec3(0, 0, -o.gravity_mps2);
    err_sq += d.squaredNorm();
    raw_err_sq += (raw - truthAccelBody(sim, e.truth_index)).squaredNorm();
    nees_sum += d.dot(C.ldlt().solve(d));
    ++n;
  });
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(1.0 / navr.output().imu_dt_s, rate, 1e-6);
  const double rmse = std::sqrt(err_sq / n), raw_rmse = std::sqrt(raw_err_sq / n), nees = nees_sum / n;
  std::printf("accel/filtered vs truth after 20 s: RMSE %.3f m/s^2 (bias not removed: %.3f), mean NEES %.2f (3 dof)\n",
              rmse, raw_rmse, nees);
  EXPECT_TRUE(finite);
  // The sensor's own noise is 0.039 m/s^2 per axis (0.068 in 3-D); the bias (0.45 m/s^2
  // in 3-D) is removed.
  EXPECT_LT(rmse, 0.15);
  EXPECT_LT(rmse, 0.5 * raw_rmse);
  // Consistent: neither overconfident (NEES >> 3) nor uselessly loose (NEES << 3).
  EXPECT_GT(nees, 0.5);
  EXPECT_LT(nees, 6.0);
}

TEST(NavigationAcceleration, CovarianceIsThatOfTheSampledErrorState) {
  // A state tilted and turning, with a correlated attitude / accelerometer-bias covariance:
  // the linearised covariance against Monte-Carlo samples of the error state.
  nav::NavOutput o;
  o.state.orientation = Quat(Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, Vec3::UnitY()) *
                             Eigen::AngleAxisd(-0.5, Vec3::UnitX()));
  o.specific_force_body_mps2 = Vec3(1.0, -2.0, 9.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix<double, 6, 6> L = Eigen::Matrix<double, 6, 6>::Zero();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c <= r; ++c) L(r, c) = (r == c ? 1.0 : 0.3) * (r < 3 ? 0.02 : 0.05) * (1.0 + 0.1 * r);
  const Eigen::Matrix<double, 6, 6> P6 = L * L.transpose();
  o.covariance.setZero();
  o.covariance.block<3, 3>(nav::ErrorStateFilter::kAtt, nav::ErrorStateFilter::kAtt) = P6.block<3, 3>(0, 0);
  o.covariance.block<3, 3>(nav::ErrorStateFilter::kAtt, nav::ErrorStateFilter::kAccelBias) = P6.block<3, 3>(0, 3);
  o.covariance.block<3, 3>(nav::ErrorStateFilter::kAccelBias, nav::ErrorStateFilter::kAtt) = P6.block<3, 3>(3, 0);
  o.covariance.block<3, 3>(nav::ErrorStateFilter::kAccelBias, nav::ErrorStateFilter::kAccelBias) = P6.block<3, 3>(3, 3);
  const Vec3 a0 = o.linearAccelerationBody();
  nav::Mat3 mc = nav::Mat3::Zero();
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, 6, 1> z;
    for (int j = 0; j < 6; ++j) z(j) = n01(rng);
    const Eigen::Matrix<double, 6, 1> dx = L * z;
    // True state: q_true = q Exp(dtheta), true bias = estimate + db_a (so f_true = f - db_a).
    nav::NavOutput t = o;
    t.state.orientation = o.state.orientation * nav::quatExp(dx.head<3>());
    t.specific_force_body_mps2 = o.specific_force_body_mps2 - dx.tail<3>();
    const Vec3 d = t.linearAccelerationBody() - a0;
    mc += d * d.transpose();
  }
  mc /= N;
  const nav::Mat3 C = o.linearAccelerationCovariance(0.0);
  std::printf("linearised vs sampled acceleration covariance, largest difference %.2e of %.2e\n",
              (C - mc).cwiseAbs().maxCoeff(), C.cwiseAbs().maxCoeff());
  EXPECT_LT((C - mc).cwiseAbs().maxCoeff(), 0.03 * C.cwiseAbs().maxCoeff());
  // The sample noise is added on the diagonal.
  EXPECT_NEAR(o.linearAccelerationCovariance(0.25)(1, 1) - C(1, 1), 0.25, 1e-12);
  // At rest and level the acceleration is zero.
  nav::NavOutput rest;
  rest.specific_force_body_mps2 = Vec3(0.0, 0.0, rest.gravity_mps2);
  EXPECT_LT(rest.linearAccelerationBody().norm(), 1e-12);
}
