// What the virtual board hides (drawHidden, ~hidden) and its calibration session
// (~session calibration): the draws depend on unit and seed as documented and stay in
// their ranges, the defaults are untouched without ~hidden, the new sensor errors act
// as their truth says, and the session's poses, turns and sphere are what the
// calibration tools need, announced by L frames in the stream.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/sim/calibration_session.h"
#include "imu_board_driver/sim/sim_options.h"
#include "imu_board_driver/sim/simulated_board.h"

using namespace imu_board;
using namespace imu_board::sim;

namespace {

SimulatedBoardConfig hiddenConfig(uint64_t unit, uint64_t seed) {
  SimulatedBoardConfig c;
  c.hidden = true;
  c.unit = unit;
  c.line.seed = seed;
  return c;
}

double mountingDeg(const SimulatedBoardConfig& c) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(c.sensors.board_from_body)).angle() * 180.0 / M_PI;
}

}  // namespace

TEST(HiddenDraws, StayInTheirRangesAndFollowUnitAndSeed) {
  for (uint64_t k = 1; k <= 20; ++k) {
    SimulatedBoardConfig h = drawHidden(hiddenConfig(k, k));
    EXPECT_GE(mountingDeg(h), 0.5 - 1e-9);
    EXPECT_LE(mountingDeg(h), 1.5 + 1e-9);
    EXPECT_LE(std::fabs(h.sensors.baro.temperature_coeff_pa_per_degc), 5.0);
    EXPECT_LE(std::fabs(h.sensors.baro.weather_drift_pa_per_s) * 3600.0, 300.0);
    EXPECT_GE(h.sensors.baro.warmup_degc, 7.0);
    EXPECT_LE(h.sensors.baro.warmup_degc, 13.0);
    EXPECT_GE(h.gps.latency_s, 0.0);
    EXPECT_LE(h.gps.latency_s, 0.2);
    EXPECT_LE(std::fabs(h.sensors.mag.field.chart_error_deg), 0.5);
    EXPECT_GE(h.geo.start_lat_deg, 44.0);
    EXPECT_LE(h.geo.start_lat_deg, 54.0);
    EXPECT_TRUE(h.flight.s_turns);
  }
  // The unit draws the hardware, the seed the day and the field.
  SimulatedBoardConfig a = drawHidden(hiddenConfig(3, 7)), b = drawHidden(hiddenConfig(3, 8)),
                       c = drawHidden(hiddenConfig(4, 7));
  EXPECT_EQ(a.sensors.baro.temperature_coeff_pa_per_degc, b.sensors.baro.temperature_coeff_pa_per_degc);
  EXPECT_TRUE(a.sensors.board_from_body.isApprox(b.sensors.board_from_body));
  EXPECT_NE(a.geo.geoid_separation_m, b.geo.geoid_separation_m);
  EXPECT_NE(a.sensors.baro.weather_drift_pa_per_s, b.sensors.baro.weather_drift_pa_per_s);
  EXPECT_NE(a.sensors.baro.temperature_coeff_pa_per_degc, c.sensors.baro.temperature_coeff_pa_per_degc);
  EXPECT_EQ(a.geo.geoid_separation_m, c.geo.geoid_separation_m);
}

TEST(HiddenDraws, WithoutHiddenTheBoardKeepsItsSettings) {
  SimulatedBoardConfig plain;
  SimulatedBoard board(plain);
  EXPECT_EQ(board.config().geo.geoid_separation_m, plain.geo.geoid_separation_m);
  EXPECT_EQ(board.config().sensors.baro.temperature_coeff_pa_per_degc, plain.sensors.baro.temperature_coeff_pa_per_degc);
  EXPECT_TRUE(board.config().sensors.board_from_body.isIdentity());
  EXPECT_TRUE(board.truthCalibration().accel_misalignment.isIdentity());
  EXPECT_TRUE(board.truthCalibration().gyro_bias_temp_coeff_dps_per_degc.isZero());
  EXPECT_FALSE(board.config().flight.s_turns);
}

TEST(HiddenDraws, TruthYamlHasTheWorldAndTheSiteFileOnlyTheChartedDeclination) {
  SimulatedBoard board(hiddenConfig(5, 5));
  std::ostringstream truth, site;
  board.writeTruthYaml(truth);
  board.writeSiteYaml(site);
  const SimulatedBoardConfig& c = board.config();
  EXPECT_NE(truth.str().find("world:"), std::string::npos);
  EXPECT_NE(truth.str().find("geoid_separation_m: " + std::to_string(c.geo.geoid_separation_m).substr(0, 5)),
            std::string::npos)
      << truth.str();
  EXPECT_NE(truth.str().find("gyro_misalignment:"), std::string::npos);
  // the site file: the declination a chart gives, nothing the survey would need
  const double charted = (c.sensors.mag.field.declination_deg + c.sensors.mag.field.chart_error_deg) * M_PI / 180.0;
  std::ostringstream want;
  want.precision(8);
  want << "declination_rad: " << charted;
  EXPECT_NE(site.str().find(want.str()), std::string::npos) << site.str();
  EXPECT_EQ(site.str().find("geoid"), std::string::npos);
  EXPECT_EQ(site.str().find("altitude"), std::string::npos);
}

// A still board warming up: the gyro's mean moves by its temperature coefficient times
// the warm-up, the accelerometer's cross-axis terms show in the level axes.
TEST(HiddenSensors, GyroBiasFollowsTheBoardTemperature) {
  SensorSuiteConfig c;
  c.gyro.bias_walk_dps_rts = 0.0;
  c.gyro.bias_temp_coeff_max_dps_per_degc = 0.02;
  c.baro.warmup_degc = 10.0;
  c.baro.warmup_tau_s = 30.0;
  SensorSuite s(c, 9, 1);
  VehicleState still;
  const double rate = 400.0;
  auto mean_gz = [&](double t0) {
    double sum = 0.0;
    for (int i = 0; i < 4000; ++i) sum += s.imu(s.truth(still, 0.0, t0 + i / rate), 1.0 / rate, rate).gz;
    return sum / 4000.0;
  };
  const double cold = mean_gz(0.0), warm = mean_gz(400.0);
  const double coeff_counts = s.truthCalibration().gyro_bias_temp_coeff_dps_per_degc.z() * 14.375;
  ASSERT_GT(std::fabs(coeff_counts), 0.01);
  const double warm_up = s.temperatureDegc(405.0) - s.temperatureDegc(5.0);
  EXPECT_NEAR(warm - cold, coeff_counts * warm_up, 0.05 + 0.05 * std::fabs(coeff_counts * warm_up));
}

TEST(CalibrationSessionTest, PosesTurnsAndSphereAreWhatTheToolsNeed) {
  CalibrationSession session;
  std::vector<std::string> names;
  for (const auto& p : session.phases()) names.push_back(p.name);
  const std::vector<std::string> poses = {"rest", "pose_-z", "pose_+x", "pose_-x", "pose_+y", "pose_-y"};
  const std::vector<Eigen::Vector3d> up_axis = {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ(),
                                                Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                                Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  for (size_t i = 0; i < poses.size(); ++i) {
    auto it = std::find(names.begin(), names.end(), poses[i]);
    ASSERT_NE(it, names.end()) << poses[i];
    const auto& p = session.phases()[it - names.begin()];
    VehicleState s = session.stateAt(p.start_s + 0.5 * p.length_s);
    // the named board axis points up within a hand's placing (1 deg), and the board is still
    const Eigen::Vector3d up_in_board = s.q_body_to_enu.conjugate() * Eigen::Vector3d::UnitZ();
    EXPECT_GT(up_in_board.dot(up_axis[i]), std::cos(1.0 * M_PI / 180.0)) << poses[i];
    EXPECT_LT(s.omega_body_radps.norm(), 1e-6) << poses[i];
  }
  // each turn: the rate integrates to 360 deg about its axis, nothing about the others
  const char* axes[] = {"turn_x", "turn_y", "turn_z"};
  for (int a = 0; a < 3; ++a) {
    auto it = std::find(names.begin(), names.end(), axes[a]);
    ASSERT_NE(it, names.end());
    const auto& p = session.phases()[it - names.begin()];
    Eigen::Vector3d angle = Eigen::Vector3d::Zero();
    const double dt = 0.0025;
    for (double t = p.start_s; t < p.start_s + p.length_s; t += dt) angle += session.stateAt(t).omega_body_radps * dt;
    EXPECT_NEAR(angle[a] * 180.0 / M_PI, 360.0, 0.5) << axes[a];
    EXPECT_NEAR(angle[(a + 1) % 3], 0.0, 1e-3);
    EXPECT_NEAR(angle[(a + 2) % 3], 0.0, 1e-3);
  }
  // the sphere: the field's direction in board axes visits all eight octants
  auto it = std::find(names.begin(), names.end(), "sphere");
  ASSERT_NE(it, names.end());
  const auto& p = session.phases()[it - names.begin()];
  const Eigen::Vector3d field = Eigen::Vector3d(0.2, 0.35, -0.9).normalized();
  int octants = 0;
  for (double t = p.start_s; t < p.start_s + p.length_s; t += 0.1) {
    Eigen::Vector3d b = session.stateAt(t).q_body_to_enu.conjugate() * field;
    octants |= 1 << ((b.x() > 0) + 2 * (b.y() > 0) + 4 * (b.z() > 0));
  }
  EXPECT_EQ(octants, 0xFF);
  // the rate matches the attitude (no jump between segments)
  for (double t = 0.01; t < session.duration_s() - 0.01; t += 0.37) {
    Eigen::Quaterniond q0 = session.stateAt(t).q_body_to_enu, q1 = session.stateAt(t + 0.001).q_body_to_enu;
    Eigen::Vector3d w = session.stateAt(t + 0.0005).omega_body_radps;
    Eigen::Quaterniond step = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * 0.001, w.normalized()));
    EXPECT_LT(step.angularDistance(q1), 1e-5) << "t " << t;
  }
}

TEST(CalibrationSessionTest, TheStreamAnnouncesEachPhaseAndStaysPut) {
  VirtualBoardOptions opt;
  std::string error;
  ASSERT_TRUE(opt.set("session", "calibration", error)) << error;
  ASSERT_TRUE(opt.set("hidden", "true", error)) << error;
  EXPECT_FALSE(opt.set("session", "dance", error));
  SimulatedBoard board(opt.sim);
  EXPECT_EQ(board.playDuration_s(), board.session().duration_s());
  OutputQueue q;
  std::string bytes;
  double max_distance = 0.0;
  bool outage = false;
  board.setTruthCallback([&](const TruthSample& s) {
    max_distance = std::max(max_distance, s.state.position_enu_m.norm());
    outage = outage || s.gps_outage;
  });
  for (double t = 0.0; !board.finished(); t += 0.5) {
    board.runUntil(t, q);
    bytes.append(q.data(), q.size());
    q.consume(q.size());
  }
  FrameDecoder dec;
  std::vector<Frame> frames;
  dec.feed(bytes.data(), bytes.size(), frames);
  dec.finish(frames);
  std::vector<std::string> marks;
  for (const Frame& f : frames) {
    std::string text(f.payload_view());
    if (f.code == 'L' && text.rfind("session: ", 0) == 0) marks.push_back(text.substr(9));
  }
  ASSERT_EQ(marks.size(), board.session().phases().size());
  for (size_t i = 0; i < marks.size(); ++i) EXPECT_EQ(marks[i], board.session().phases()[i].name);
  EXPECT_EQ(max_distance, 0.0);
  EXPECT_FALSE(outage);
}
