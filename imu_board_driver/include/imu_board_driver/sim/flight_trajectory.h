// Simulated flight of an RC aircraft in a local ENU frame around the start point:
// still on the ground, take-off run, climb (with a turn), circuits of straight legs and
// coordinated banked turns (optionally S-turns), descent, flare, roll-out, still again.
//
// The flight is built from three smooth profiles: airspeed V(t), heading rate
// psi_dot(t) and flight-path angle gamma(t). Each is a constant plus a sum of steps
// blended by a degree-7 smoothstep, so each is C3; velocity v = V * d(psi, gamma) and
// acceleration follow analytically, position is v integrated exactly enough (5-point
// Gauss-Legendre on a 50 ms grid). The body x axis points along the velocity (no angle
// of attack or sideslip) and the body is rolled so that the specific force has no
// lateral component: a perfectly coordinated turn, bank = atan(V psi_dot / g) in level
// flight. Angular rate and angular acceleration are central differences of the
// analytic attitude (error ~1e-8 rad/s).
//
// Host-only simulation code (Eigen, heap, exceptions are fine here).
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace imu_board {
namespace sim {

constexpr double kGravityMps2 = 9.80665;  // standard gravity, also the sim's local g

struct FlightConfig {
  double duration_s = 150.0;        // whole flight, ground phases included (>= 70 s)
  double ground_still_s = 8.0;      // still before the take-off run (filters align)
  double final_still_s = 4.0;       // still after the roll-out
  double initial_yaw_rad = 1.0472;  // ENU yaw (from east, counter-clockwise) on the ground
  double takeoff_speed_mps = 13.0;
  double climb_speed_mps = 15.0;
  double climb_angle_rad = 0.12;    // ~7 deg
  double climb_s = 22.0;
  double cruise_speed_mps = 16.0;   // legs vary around it between 12 and 20 m/s
  double leg_s = 7.0;               // straight leg between turns
  double landing_speed_mps = 13.0;
  double descent_s = 26.0;          // the descent angle is solved so that it lands at z = 0
  bool s_turns = false;             // every third circuit turn an S-turn (90 deg right, 270 deg left)
};

struct VehicleState {
  double t_s = 0.0;
  Eigen::Vector3d position_enu_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_enu_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_enu_mps2 = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_body_to_enu = Eigen::Quaterniond::Identity();  // body FLU -> ENU
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_dot_body_radps2 = Eigen::Vector3d::Zero();
  bool on_ground = true;

  // Specific force in the body frame at the body origin: R^T (a - g), g = (0, 0, -9.81).
  Eigen::Vector3d specificForceBody() const;
};

class FlightTrajectory {
 public:
  // Throws std::invalid_argument when the duration is too short for the phases.
  explicit FlightTrajectory(const FlightConfig& config = FlightConfig());

  // State at t (clamped to [0, duration]: still on the ground outside).
  VehicleState stateAt(double t_s) const;
  double duration_s() const { return duration_s_; }
  // Time of the first movement and of the end of the roll-out.
  double takeoffStart_s() const { return takeoff_start_s_; }
  double landedStill_s() const { return landed_still_s_; }
  // Descent angle found by the landing solver (rad, negative).
  double descentAngle_rad() const { return descent_angle_rad_; }

  // One smooth step of a profile: value += delta * S7((t - start) / length).
  struct Step {
    double start_s;
    double length_s;
    double delta;
  };

 private:
  struct Profile {
    double initial = 0.0;
    std::vector<Step> steps;
    // value, first and second derivative
    void eval(double t, double& x, double& xd) const;
    double integral(double t) const;  // of the value from 0 to t
  };

  void plan(const FlightConfig& c);
  void buildPositionTable();
  Eigen::Vector3d velocityAt(double t) const;
  Eigen::Matrix3d attitudeAt(double t) const;
  Eigen::Vector3d omegaAt(double t) const;
  void kinematics(double t, Eigen::Vector3d& v, Eigen::Vector3d& a) const;

  double duration_s_ = 0.0;
  double takeoff_start_s_ = 0.0;
  double landed_still_s_ = 0.0;
  double descent_angle_rad_ = 0.0;
  double initial_yaw_rad_ = 0.0;
  Profile speed_;      // m/s
  Profile yaw_rate_;   // rad/s
  Profile gamma_;      // rad
  size_t descent_step_index_ = 0;
  size_t flare_step_index_ = 0;
  static constexpr double kTableStep_s = 0.05;
  std::vector<Eigen::Vector3d> position_table_;
};

}  // namespace sim
}  // namespace imu_board
