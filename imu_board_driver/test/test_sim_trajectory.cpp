// The simulated flight is physically consistent: position, velocity, acceleration,
// attitude and angular rate agree with each other; turns are coordinated; it takes off
// from and lands on the ground; banks and speeds are in the RC-aircraft range.
#include <gtest/gtest.h>

#include <cmath>

#include "imu_board_driver/sim/flight_trajectory.h"

using namespace imu_board::sim;

namespace {
double rollOf(const Eigen::Quaterniond& q) {
  Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(2, 1), r(2, 2));
}
}  // namespace

class TrajectoryTest : public ::testing::Test {
 protected:
  FlightTrajectory traj{FlightConfig()};
};

TEST_F(TrajectoryTest, PositionVelocityAccelerationAgree) {
  const double h = 1e-3;
  for (double t = 0.05; t < traj.duration_s() - 0.05; t += 0.173) {
    VehicleState s = traj.stateAt(t), a = traj.stateAt(t - h), b = traj.stateAt(t + h);
    Eigen::Vector3d v_fd = (b.position_enu_m - a.position_enu_m) / (2 * h);
    Eigen::Vector3d a_fd = (b.velocity_enu_mps - a.velocity_enu_mps) / (2 * h);
    ASSERT_LT((v_fd - s.velocity_enu_mps).norm(), 1e-4) << "t=" << t;
    ASSERT_LT((a_fd - s.accel_enu_mps2).norm(), 1e-3) << "t=" << t;
  }
}

TEST_F(TrajectoryTest, QuaternionDerivativeMatchesAngularRate) {
  const double h = 1e-3;
  for (double t = 0.05; t < traj.duration_s() - 0.05; t += 0.137) {
    VehicleState s = traj.stateAt(t), a = traj.stateAt(t - h), b = traj.stateAt(t + h);
    // qdot = 0.5 q * (0, w): compare component-wise finite differences of q
    Eigen::Vector4d qa = a.q_body_to_enu.coeffs(), qb = b.q_body_to_enu.coeffs();
    if (qa.dot(qb) < 0) qb = -qb;
    Eigen::Vector4d qdot_fd = (qb - qa) / (2 * h);
    Eigen::Quaterniond w(0, s.omega_body_radps.x(), s.omega_body_radps.y(), s.omega_body_radps.z());
    Eigen::Quaterniond q = s.q_body_to_enu;
    if (q.coeffs().dot(qa) < 0) q.coeffs() = -q.coeffs();
    Eigen::Vector4d qdot = 0.5 * (q * w).coeffs();
    ASSERT_LT((qdot_fd - qdot).norm(), 1e-5) << "t=" << t;
    Eigen::Vector3d wdot_fd = (b.omega_body_radps - a.omega_body_radps) / (2 * h);
    ASSERT_LT((wdot_fd - s.omega_dot_body_radps2).norm(), 1e-3) << "t=" << t;
  }
}

TEST_F(TrajectoryTest, AtRestSpecificForceIsPlusGOnZ) {
  for (double t : {0.0, 1.0, 5.0, traj.duration_s() - 0.5}) {
    VehicleState s = traj.stateAt(t);
    Eigen::Vector3d f = s.specificForceBody();
    EXPECT_NEAR(f.x(), 0.0, 1e-9);
    EXPECT_NEAR(f.y(), 0.0, 1e-9);
    EXPECT_NEAR(f.z(), kGravityMps2, 1e-9);
    EXPECT_TRUE(s.on_ground);
    EXPECT_LT(s.omega_body_radps.norm(), 1e-9);
  }
}

TEST_F(TrajectoryTest, TurnsAreCoordinated) {
  double max_bank = 0.0;
  int level_turn_samples = 0;
  for (double t = 0.0; t < traj.duration_s(); t += 0.05) {
    VehicleState s = traj.stateAt(t);
    // no lateral specific force, ever (at the body origin)
    ASSERT_NEAR(s.specificForceBody().y(), 0.0, 1e-9) << "t=" << t;
    double bank = std::fabs(rollOf(s.q_body_to_enu));
    max_bank = std::max(max_bank, bank);
    // in level flight at constant speed the bank is atan(V * yaw_rate / g)
    double speed = s.velocity_enu_mps.norm();
    Eigen::Vector3d w_world = s.q_body_to_enu * s.omega_body_radps;
    double along = s.accel_enu_mps2.dot(s.velocity_enu_mps) / std::max(speed, 1e-9);
    if (!s.on_ground && std::fabs(s.velocity_enu_mps.z()) < 1e-6 && std::fabs(s.accel_enu_mps2.z()) < 1e-6 &&
        std::fabs(along) < 1e-6 && std::fabs(w_world.z()) > 0.05) {
      ++level_turn_samples;
      ASSERT_NEAR(bank, std::atan(speed * std::fabs(w_world.z()) / kGravityMps2), 1e-5) << "t=" << t;
    }
  }
  EXPECT_GT(level_turn_samples, 100);
  EXPECT_GT(max_bank * 180 / M_PI, 19.9);
  EXPECT_LT(max_bank * 180 / M_PI, 35.1);
}

TEST_F(TrajectoryTest, TakesOffFliesAndLands) {
  double max_speed = 0.0, max_alt = 0.0, min_alt = 0.0;
  for (double t = 0.0; t <= traj.duration_s(); t += 0.1) {
    VehicleState s = traj.stateAt(t);
    max_speed = std::max(max_speed, s.velocity_enu_mps.norm());
    max_alt = std::max(max_alt, s.position_enu_m.z());
    min_alt = std::min(min_alt, s.position_enu_m.z());
    if (t > traj.takeoffStart_s() + 25.0 && t < traj.landedStill_s() - 30.0) {
      EXPECT_GE(s.velocity_enu_mps.norm(), 12.0 - 1e-6) << "t=" << t;
      EXPECT_FALSE(s.on_ground);
    }
  }
  EXPECT_LE(max_speed, 20.0 + 1e-6);
  EXPECT_GT(max_alt, 30.0);
  EXPECT_GT(min_alt, -1e-6);  // never below the ground
  VehicleState end = traj.stateAt(traj.duration_s());
  EXPECT_NEAR(end.position_enu_m.z(), 0.0, 1e-6);
  EXPECT_LT(end.velocity_enu_mps.norm(), 1e-9);
  EXPECT_LT(traj.descentAngle_rad(), 0.0);
  EXPECT_GT(traj.descentAngle_rad(), -0.3);
}

TEST(Trajectory, DurationIsConfigurableAndTooShortIsRefused) {
  FlightConfig c;
  c.duration_s = 600.0;
  FlightTrajectory longer(c);
  EXPECT_NEAR(longer.stateAt(600.0).position_enu_m.z(), 0.0, 1e-6);
  EXPECT_GT(longer.stateAt(300.0).position_enu_m.z(), 20.0);
  c.duration_s = 40.0;
  EXPECT_THROW(FlightTrajectory{c}, std::invalid_argument);
}
