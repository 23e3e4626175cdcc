#include "imu_board_driver/sim/calibration_session.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imu_board {
namespace sim {
namespace {

// Degree-5 smoothstep: 0 -> 1 with zero first and second derivative at both ends.
double smooth(double u) {
  u = std::min(1.0, std::max(0.0, u));
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

// Its integral from 0 to u (u in [0, 1]).
double smoothIntegral(double u) {
  u = std::min(1.0, std::max(0.0, u));
  return u * u * u * u * (2.5 - 3.0 * u + u * u);
}

// Time run through by a rate that ramps up over r, holds, and ramps down over r before L.
double easedTime(double s, double length, double r) {
  s = std::min(length, std::max(0.0, s));
  double tau = r * smoothIntegral(s / r) + std::max(0.0, s - r);
  if (s > length - r) tau -= r * smoothIntegral((s - (length - r)) / r);
  return tau;
}

Eigen::Quaterniond axisAngle(const Eigen::Vector3d& axis, double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
}

// A hand-placed board: each position a little off the ideal one (deg about x, y).
Eigen::Quaterniond placed(const Eigen::Quaterniond& ideal, double tilt_x_deg, double tilt_y_deg) {
  return axisAngle(Eigen::Vector3d::UnitX(), tilt_x_deg * M_PI / 180.0) *
         axisAngle(Eigen::Vector3d::UnitY(), tilt_y_deg * M_PI / 180.0) * ideal;
}

constexpr double kTumbleRamp_s = 5.0;
constexpr double kDiff_s = 1e-4;  // central differences of the attitude

}  // namespace

CalibrationSession::CalibrationSession(const CalibrationSessionConfig& c) : config_(c) {
  if (!(c.rest_s > 0 && c.pose_hold_s > 0 && c.move_s > 0 && c.turn_still_s > 0 && c.turn_s > 0 &&
        c.sphere_s > 2 * kTumbleRamp_s && c.warmup_s >= 0))
    throw std::invalid_argument("calibration session: every phase needs a positive length");
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond heading = axisAngle(z, c.initial_yaw_rad);
  const Eigen::Quaterniond level = heading;
  last_ = level;
  add("rest", Kind::kHold, c.rest_s, level);
  // The six positions: the named board axis up (the rest above is the first, +z up).
  struct Pose { const char* name; Eigen::Quaterniond q; };
  const Pose poses[] = {
      {"pose_-z", placed(heading * axisAngle(x, M_PI), 0.4, -0.3)},
      {"pose_+x", placed(heading * axisAngle(y, -M_PI / 2), -0.5, 0.2)},
      {"pose_-x", placed(heading * axisAngle(y, M_PI / 2), 0.3, 0.6)},
      {"pose_+y", placed(heading * axisAngle(x, M_PI / 2), -0.2, -0.4)},
      {"pose_-y", placed(heading * axisAngle(x, -M_PI / 2), 0.6, 0.1)},
  };
  for (const Pose& p : poses) {
    add("move", Kind::kMove, c.move_s, p.q);
    add(p.name, Kind::kHold, c.pose_hold_s, p.q);
  }
  add("move", Kind::kMove, c.move_s, level);
  // The measured turns, one about each board axis, still before and after.
  const double angle = c.turn_deg * M_PI / 180.0;
  const struct { const char* name; Eigen::Vector3d axis; } turns[] = {{"turn_x", x}, {"turn_y", y}, {"turn_z", z}};
  for (const auto& t : turns) {
    add(t.name, Kind::kHold, c.turn_still_s, last_);
    add(t.name, Kind::kTurn, c.turn_s, last_, t.axis, angle);
    add(t.name, Kind::kHold, c.turn_still_s, last_);
  }
  add("move", Kind::kMove, c.move_s, level);
  // The sphere: three rotations at incommensurate rates cover every direction of the field.
  add("sphere", Kind::kTumble, c.sphere_s, level);
  add("move", Kind::kMove, c.move_s, level);
  add("warmup", Kind::kHold, c.warmup_s, level);
}

void CalibrationSession::add(const std::string& name, Kind kind, double length_s, const Eigen::Quaterniond& to,
                             const Eigen::Vector3d& axis, double angle_rad) {
  Segment s{kind, duration_s_, length_s, last_, to, axis, angle_rad};
  if (kind == Kind::kHold) s.from = to;
  segments_.push_back(s);
  if (phases_.empty() || phases_.back().name != name)
    phases_.push_back({name, duration_s_, length_s});
  else
    phases_.back().length_s += length_s;
  duration_s_ += length_s;
  // the attitude at the segment's end is where the next one starts
  const double end = duration_s_;
  last_ = attitudeAt(end);
}

size_t CalibrationSession::phaseAt(double t) const {
  for (size_t i = phases_.size(); i-- > 0;)
    if (t >= phases_[i].start_s) return i;
  return 0;
}

Eigen::Quaterniond CalibrationSession::attitudeAt(double t) const {
  t = std::min(duration_s_, std::max(0.0, t));
  size_t i = 0;
  while (i + 1 < segments_.size() && t >= segments_[i + 1].start_s) ++i;
  const Segment& s = segments_[i];
  const double u = (t - s.start_s) / s.length_s;
  switch (s.kind) {
    case Kind::kHold: return s.from;
    case Kind::kMove: return s.from.slerp(smooth(u), s.to).normalized();
    case Kind::kTurn: return (s.from * axisAngle(s.axis, s.angle_rad * smooth(u))).normalized();
    case Kind::kTumble: {
      const double tau = easedTime(t - s.start_s, s.length_s, kTumbleRamp_s);
      return (s.from * axisAngle(Eigen::Vector3d::UnitZ(), 2 * M_PI * tau / 37.0) *
              axisAngle(Eigen::Vector3d::UnitY(), 2 * M_PI * tau / 23.0) *
              axisAngle(Eigen::Vector3d::UnitX(), 2 * M_PI * tau / 29.0)).normalized();
    }
  }
  return s.from;
}

// Body angular rate from the attitude's central difference: q(t+h) = q(t-h) exp(w 2h / 2).
Eigen::Vector3d CalibrationSession::omegaAt(double t) const {
  Eigen::Quaterniond d = attitudeAt(t - kDiff_s).conjugate() * attitudeAt(t + kDiff_s);
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  Eigen::AngleAxisd aa(d);
  return aa.axis() * aa.angle() / (2.0 * kDiff_s);
}

VehicleState CalibrationSession::stateAt(double t) const {
  VehicleState s;
  s.t_s = t;
  s.q_body_to_enu = attitudeAt(t);
  const double lo = std::max(kDiff_s, std::min(duration_s_ - kDiff_s, t));
  s.omega_body_radps = omegaAt(lo);
  s.omega_dot_body_radps2 = (omegaAt(lo + 10 * kDiff_s) - omegaAt(lo - 10 * kDiff_s)) / (20.0 * kDiff_s);
  s.on_ground = true;
  return s;
}

}  // namespace sim
}  // namespace imu_board
