// The navigation core moved from outside: the request checks (what is refused and why),
// set pose (state and covariance where asked, biases kept, the filter recovers) and
// set datum (the same place on the earth, re-expressed; kept across a reset).
#include "imu_fusion/navigation/control.h"
#include "imu_fusion/navigation/navigator.h"
#include "test_navigation_flight_sim.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace nav = imu_fusion::navigation;
using nav::Mat3;
using nav::Mat6;
using nav::Quat;
using nav::Vec3;
using nav_sim::EventType;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nav::NavigatorConfig configFor(const nav_sim::SimConfig& s) {
  nav::NavigatorConfig c;
  c.accel_lever_arm_m = s.accel_lever_arm_m;
  c.gps_antenna_lever_arm_m = s.gps_antenna_lever_arm_m;
  c.declination_rad = 0.1;
  c.gravity_mps2 = s.gravity_mps2;
  c.process_noise.gps_bias_stddev_v_m = s.gps_gm_v_m;
  return c;  // datum: the first fix (moved by the tests)
}

void feed(nav::Navigator& n, const nav_sim::Event& e) {
  switch (e.type) {
    case EventType::kImu: n.addImu(e.imu); break;
    case EventType::kMag: n.addMag(e.mag); break;
    case EventType::kBaro: n.addBaro(e.baro); break;
    case EventType::kGpsFix: n.addGpsFix(e.fix); break;
    case EventType::kGpsVel: n.addGpsVelocity(e.vel); break;
  }
}

/// Position error against the truth, in the simulator's ENU (through geodetic).
double positionError(const nav::Navigator& n, const nav_sim::FlightSim& sim, const nav_sim::Truth& tr) {
  double lat = 0.0, lon = 0.0, h = 0.0;
  n.datum().toGeodetic(n.filter().state().position_m, &lat, &lon, &h);
  return (sim.datum().toEnu(lat, lon, h) - tr.p_m).norm();
}

double minEigenvalue(const nav::ErrorCovariance& P) {
  return Eigen::SelfAdjointEigenSolver<nav::ErrorCovariance>(P, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

nav_sim::FlightSim shortFlight(double rest_s = 3.0) {
  nav_sim::SimConfig sc;
  sc.rest_s = rest_s;
  return nav_sim::FlightSim(sc, {{8.0, 2.0, 0.0, 0.0}, {30.0, 0.0, 0.1, 0.05}, {30.0, 0.0, -0.1, 0.0}});
}

}  // namespace

TEST(NavigationControl, CovarianceCheck) {
  EXPECT_EQ(nav::checkCovariance(Mat6::Identity()), "");
  EXPECT_EQ(nav::checkCovariance(Mat6::Zero()), "");  // semidefinite is enough
  Mat6 c = Mat6::Identity();
  c(1, 1) = kNaN;
  EXPECT_NE(nav::checkCovariance(c).find("not finite"), std::string::npos);
  c = Mat6::Identity();
  c(0, 1) = 0.5;
  EXPECT_NE(nav::checkCovariance(c).find("not symmetric"), std::string::npos);
  c(1, 0) = 0.5;
  EXPECT_EQ(nav::checkCovariance(c), "");
  c(0, 1) = c(1, 0) = 2.0;  // |correlation| > 1: indefinite
  EXPECT_NE(nav::checkCovariance(c).find("positive semidefinite"), std::string::npos);
  c = Mat6::Identity();
  c(5, 5) = -1e-3;
  EXPECT_NE(nav::checkCovariance(c).find("positive semidefinite"), std::string::npos);
}

TEST(NavigationControl, PoseAndDatumChecks) {
  nav::PoseRequest r;
  EXPECT_EQ(nav::checkPose(r), "");
  r.position_m.x() = kNaN;
  EXPECT_NE(nav::checkPose(r).find("position not finite"), std::string::npos);
  r.position_m = Vec3(2e5, 0.0, 0.0);
  EXPECT_NE(nav::checkPose(r).find("from the datum"), std::string::npos);
  r.position_m.setZero();
  r.orientation = Quat(0.0, 0.0, 0.0, 0.0);
  EXPECT_NE(nav::checkPose(r).find("unit quaternion"), std::string::npos);
  r.orientation = Quat(kNaN, 0.0, 0.0, 1.0);
  EXPECT_NE(nav::checkPose(r).find("orientation not finite"), std::string::npos);

  EXPECT_EQ(nav::checkDatum(50.0, 19.9, 260.0), "");
  EXPECT_EQ(nav::checkDatum(-90.0, 359.0, -100.0), "");
  EXPECT_NE(nav::checkDatum(kNaN, 19.9, 260.0).find("not finite"), std::string::npos);
  EXPECT_NE(nav::checkDatum(90.5, 19.9, 260.0).find("latitude"), std::string::npos);
  EXPECT_NE(nav::checkDatum(50.0, -180.5, 260.0).find("longitude"), std::string::npos);
  EXPECT_NE(nav::checkDatum(50.0, 19.9, 2e5).find("altitude"), std::string::npos);
}

TEST(NavigationControl, SetPoseRefusedUntilRunningAndOnBadInput) {
  nav::Navigator n;
  nav::PoseRequest r;
  const nav::ControlResult res = n.setPose(r);
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.message.find("not running"), std::string::npos) << res.message;

  const nav_sim::FlightSim sim = shortFlight();
  nav::Navigator m(configFor(sim.config()));
  for (const nav_sim::Event& e : sim.events()) {
    feed(m, e);
    if (m.running() && e.t_s > 6.0) break;
  }
  ASSERT_TRUE(m.running());
  const nav::NominalState before = m.filter().state();
  r.position_m = Vec3(kNaN, 0.0, 0.0);
  EXPECT_FALSE(m.setPose(r).ok);
  r.position_m.setZero();
  r.covariance(0, 0) = -1.0;
  EXPECT_FALSE(m.setPose(r).ok);
  // Refused: nothing moved.
  EXPECT_EQ(m.filter().state().position_m, before.position_m);
  EXPECT_EQ(m.filter().state().velocity_mps, before.velocity_mps);
}

TEST(NavigationControl, SetPoseMovesStateKeepsBiasesAndRecovers) {
  // Set at rest before take-off (velocity zero), then in flight keeping the velocity.
  const nav_sim::FlightSim sim = shortFlight(8.0);
  nav::Navigator n(configFor(sim.config()));
  bool done = false, kept_done = false;
  double err_end = -1.0, min_eig = 1.0;
  for (const nav_sim::Event& e : sim.events()) {
    feed(n, e);
    if (!n.running() || e.type != EventType::kImu) continue;
    if (!done && e.t_s > 6.0) {
      done = true;
      const nav::NominalState before = n.filter().state();
      nav::PoseRequest r;
      r.position_m = before.position_m + Vec3(30.0, -20.0, 5.0);
      r.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ())) * before.orientation;
      r.covariance = Mat6::Zero();
      r.covariance.diagonal() << 4.0, 4.0, 9.0, 1e-3, 2e-3, 0.04;
      r.covariance(0, 5) = r.covariance(5, 0) = 0.1;  // position-yaw correlation, map axes
      const nav::ControlResult res = n.setPose(r);
      ASSERT_TRUE(res.ok) << res.message;
      const nav::NavOutput o = n.output();
      EXPECT_LT((o.state.position_m - r.position_m).norm(), 1e-9);
      EXPECT_LT(o.state.orientation.angularDistance(r.orientation), 1e-9);
      EXPECT_EQ(o.state.velocity_mps, Vec3::Zero());
      EXPECT_EQ(o.state.gyro_bias_rps, before.gyro_bias_rps);
      EXPECT_EQ(o.state.accel_bias_mps2, before.accel_bias_mps2);
      // The covariance where asked: position, and the attitude about the map axes.
      EXPECT_LT((o.positionCovariance() - r.covariance.block<3, 3>(0, 0)).norm(), 1e-9);
      EXPECT_LT((o.attitudeCovarianceWorld() - r.covariance.block<3, 3>(3, 3)).norm(), 1e-9);
      const Mat3 R = o.state.orientation.toRotationMatrix();
      EXPECT_LT((o.covariance.block<3, 3>(0, 6) * R.transpose() - r.covariance.block<3, 3>(0, 3)).norm(), 1e-9);
      EXPECT_GE(minEigenvalue(o.covariance), 0.0);
      // odom restarts at the new pose.
      EXPECT_LT((o.odom_position_m - r.position_m).norm(), 1e-9);
    }
    if (done && !kept_done && e.t_s > 40.0) {
      kept_done = true;
      std::printf("set pose: position error %.2f m 34 s after the move at rest\n", positionError(n, sim, sim.truth()[e.truth_index]));
      const Vec3 v = n.filter().state().velocity_mps;
      nav::PoseRequest r;
      r.position_m = n.filter().state().position_m + Vec3(-15.0, 10.0, 0.0);
      r.orientation = n.filter().state().orientation;
      r.keep_velocity = true;
      ASSERT_TRUE(n.setPose(r).ok);
      EXPECT_EQ(n.filter().state().velocity_mps, v);
      // A zero covariance gets the floors, never a singular filter.
      EXPECT_GE(n.filter().covariance()(0, 0), nav::kPosePositionVarianceFloorM2);
    }
    min_eig = std::min(min_eig, minEigenvalue(n.filter().covariance()));
    err_end = positionError(n, sim, sim.truth()[e.truth_index]);
  }
  ASSERT_TRUE(done && kept_done);
  EXPECT_GT(min_eig, -1e-9);
  // The GPS brings the filter back from the 18 m the pose was moved by (certain of it:
  // the fixes are gated until the re-acquisition).
  EXPECT_LT(err_end, 10.0) << "final position error " << err_end << " m";
  std::printf("set pose: final position error %.2f m\n", err_end);
}

TEST(NavigationControl, SetDatumKeepsThePlaceAndSurvivesReset) {
  const nav_sim::FlightSim sim = shortFlight();
  nav::Navigator n(configFor(sim.config()));
  bool done = false;
  double err_before = -1.0, err_end = -1.0;
  const double lat1 = sim.config().datum_lat_deg + 0.02, lon1 = sim.config().datum_lon_deg - 0.03, h1 = 300.0;
  for (const nav_sim::Event& e : sim.events()) {
    feed(n, e);
    if (!n.running() || e.type != EventType::kImu) continue;
    const nav_sim::Truth& tr = sim.truth()[e.truth_index];
    if (!done && e.t_s > 20.0) {
      done = true;
      err_before = positionError(n, sim, tr);
      const nav::NavOutput o0 = n.output();
      double lat0 = 0, lon0 = 0, al0 = 0;
      n.datum().toGeodetic(o0.state.position_m, &lat0, &lon0, &al0);
      // Refused requests leave the datum alone.
      const double lat_datum0 = n.datum().latitudeDeg();
      EXPECT_FALSE(n.setDatum(kNaN, lon1, h1).ok);
      EXPECT_FALSE(n.setDatum(95.0, lon1, h1).ok);
      EXPECT_DOUBLE_EQ(n.datum().latitudeDeg(), lat_datum0);
      const nav::ControlResult res = n.setDatum(lat1, lon1, h1);
      ASSERT_TRUE(res.ok) << res.message;
      EXPECT_DOUBLE_EQ(n.datum().latitudeDeg(), lat1);
      const nav::NavOutput o1 = n.output();
      double lat = 0, lon = 0, al = 0;
      n.datum().toGeodetic(o1.state.position_m, &lat, &lon, &al);
      // The same place, speed, attitude and uncertainty, in other coordinates.
      EXPECT_NEAR(lat, lat0, 1e-9);
      EXPECT_NEAR(lon, lon0, 1e-9);
      EXPECT_NEAR(al, al0, 1e-4);
      EXPECT_GT((o1.state.position_m - o0.state.position_m).norm(), 1000.0);
      EXPECT_NEAR(o1.state.velocity_mps.norm(), o0.state.velocity_mps.norm(), 1e-9);
      EXPECT_NEAR(o1.covariance.trace(), o0.covariance.trace(), 1e-6 * o0.covariance.trace());
      // Turned by the angle between the two ENU frames (km apart: well under 0.1 deg).
      const double turn = o1.state.orientation.angularDistance(o0.state.orientation);
      EXPECT_GT(turn, 0.0);
      EXPECT_LT(turn, 1e-3);
      EXPECT_GE(minEigenvalue(o1.covariance), -1e-9);
    }
    err_end = positionError(n, sim, tr);
  }
  ASSERT_TRUE(done);
  EXPECT_LT(err_end, std::max(8.0, 2.0 * err_before)) << "before the move " << err_before << " m";
  std::printf("set datum: position error %.2f m before the move, %.2f m at the end\n", err_before, err_end);
  n.reset();
  EXPECT_TRUE(n.datum().isSet());
  EXPECT_DOUBLE_EQ(n.datum().latitudeDeg(), lat1);
  EXPECT_DOUBLE_EQ(n.datum().altitudeM(), h1);
}

TEST(NavigationControl, SetDatumBeforeInitialisationIsTheOrigin) {
  const nav_sim::FlightSim sim = shortFlight();
  nav::Navigator n(configFor(sim.config()));
  ASSERT_TRUE(n.setDatum(sim.config().datum_lat_deg, sim.config().datum_lon_deg, sim.config().datum_alt_m).ok);
  double err = -1.0;
  for (const nav_sim::Event& e : sim.events()) {
    feed(n, e);
    if (n.running() && e.type == EventType::kImu) err = (n.filter().state().position_m - sim.truth()[e.truth_index].p_m).norm();
  }
  // The truth is in the simulator's ENU: the same frame only if the datum held.
  EXPECT_LT(err, 8.0);
  EXPECT_DOUBLE_EQ(n.datum().latitudeDeg(), sim.config().datum_lat_deg);
}

namespace {

struct CfgEntry {
  std::string type;
  double value;
};

/// The entries of cfg/Navigation.cfg: name -> (double_t | int_t | bool_t, default).
std::map<std::string, CfgEntry> readNavigationCfg() {
  std::ifstream in(NAVIGATION_CFG);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, CfgEntry> cfg;
  const std::regex re(R"re(\.add\("([a-z0-9_]+)", (double_t|int_t|bool_t), 0, "[^"]*", ([-0-9.e+]+|True|False))re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[3];
    cfg[(*it)[1]] = {(*it)[2], v == "True" ? 1.0 : v == "False" ? 0.0 : std::stod(v)};
  }
  return cfg;
}

const char* typeOf(const double&) { return "double_t"; }
const char* typeOf(const int&) { return "int_t"; }
const char* typeOf(const bool&) { return "bool_t"; }

}  // namespace

// cfg/Navigation.cfg lists exactly the core's tunables, with its types and defaults.
TEST(NavigationControl, CfgMatchesCore) {
  const std::map<std::string, CfgEntry> cfg = readNavigationCfg();
  ASSERT_GT(cfg.size(), 20u) << NAVIGATION_CFG;
  nav::NavigatorConfig defaults;
  std::size_t n = 0;
  nav::visitTunables(defaults, [&](const char* name, auto& ref) {
    ++n;
    const auto it = cfg.find(name);
    ASSERT_NE(it, cfg.end()) << name << " missing in Navigation.cfg";
    EXPECT_EQ(it->second.type, typeOf(ref)) << name;
    const double v = static_cast<double>(ref);
    EXPECT_NEAR(it->second.value, v, 1e-12 + 1e-9 * std::fabs(v)) << name;
  });
  EXPECT_EQ(n, cfg.size()) << "Navigation.cfg has entries the core does not tune";
}
