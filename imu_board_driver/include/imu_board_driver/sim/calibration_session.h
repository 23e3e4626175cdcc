// A calibration session on the virtual board (thesis 3.4), played instead of a flight:
// the board rests level (gyro offset), is put in the six positions (accelerometer offset
// and gain, 3.35/3.36), turned by a known angle about each of its axes with a still
// moment before and after (gyro gain, 3.38), tumbled through all orientations (the
// magnetometer's sphere), and left still while it warms up (barometer temperature
// coefficient). The board stays at the start point; each phase starts with an L frame
// "session: <phase>" so the recording can be split as the operator's prompts split it.
//
// Host-only simulation code (Eigen, heap, exceptions are fine here).
#pragma once

#include <string>
#include <vector>

#include "imu_board_driver/sim/flight_trajectory.h"

namespace imu_board {
namespace sim {

struct CalibrationSessionConfig {
  double rest_s = 20.0;         // still and level at power-on
  double pose_hold_s = 8.0;     // each of the six positions
  double move_s = 3.0;          // from one position to the next
  double turn_still_s = 4.0;    // still before and after each measured turn
  double turn_s = 8.0;          // one measured turn
  double turn_deg = 360.0;      // its angle
  double sphere_s = 120.0;      // tumbling through all orientations
  double warmup_s = 600.0;      // still at the end while the board warms up
  double initial_yaw_rad = 1.0472;
};

class CalibrationSession {
 public:
  struct Phase {
    std::string name;  // rest, pose_-z, ..., turn_x, turn_y, turn_z, sphere, warmup, move
    double start_s;
    double length_s;
  };

  explicit CalibrationSession(const CalibrationSessionConfig& config = CalibrationSessionConfig());

  // State at session time t (clamped to [0, duration]); the position stays at the origin.
  VehicleState stateAt(double t_s) const;
  double duration_s() const { return duration_s_; }
  const std::vector<Phase>& phases() const { return phases_; }
  // Index of the phase at t (the last one after the end).
  size_t phaseAt(double t_s) const;

 private:
  enum class Kind { kHold, kMove, kTurn, kTumble };
  struct Segment {
    Kind kind;
    double start_s, length_s;
    Eigen::Quaterniond from, to;  // hold: from; move: from -> to; turn/tumble: from is the start
    Eigen::Vector3d axis;         // turn: board axis
    double angle_rad;             // turn
  };
  void add(const std::string& name, Kind kind, double length_s, const Eigen::Quaterniond& to,
           const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ(), double angle_rad = 0.0);
  Eigen::Quaterniond attitudeAt(double t_s) const;
  Eigen::Vector3d omegaAt(double t_s) const;

  CalibrationSessionConfig config_;
  std::vector<Segment> segments_;
  std::vector<Phase> phases_;
  Eigen::Quaterniond last_;
  double duration_s_ = 0.0;
};

}  // namespace sim
}  // namespace imu_board
