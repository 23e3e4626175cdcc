#include "imu_board_driver/sim/flight_trajectory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imu_board {
namespace sim {
namespace {

// Degree-7 smoothstep: S(0)=0, S(1)=1, first three derivatives zero at both ends (C3).
double s7(double s) { return s * s * s * s * (35.0 + s * (-84.0 + s * (70.0 - 20.0 * s))); }
double s7d(double s) { double u = s * (1.0 - s); return 140.0 * u * u * u; }
// Integral of S from 0 to s.
double s7i(double s) {
  return s * s * s * s * s * (7.0 + s * (-14.0 + s * (10.0 - 2.5 * s)));
}

// Unit vector of a heading (ENU yaw) and flight-path angle, and its partial derivatives.
Eigen::Vector3d direction(double psi, double gamma) {
  return {std::cos(gamma) * std::cos(psi), std::cos(gamma) * std::sin(psi), std::sin(gamma)};
}

// 5-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kGlX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                            0.5384693101056831, 0.9061798459386640};
constexpr double kGlW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                            0.4786286704993665, 0.2369268850561891};

Eigen::Vector3d vee(const Eigen::Matrix3d& r) {
  // Rotation vector of a rotation matrix via the quaternion (accurate near identity).
  Eigen::Quaterniond q(r);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  double n = q.vec().norm();
  if (n < 1e-300) return Eigen::Vector3d::Zero();
  return q.vec() * (2.0 * std::atan2(n, q.w()) / n);
}

}  // namespace

Eigen::Vector3d VehicleState::specificForceBody() const {
  Eigen::Vector3d f_enu = accel_enu_mps2 + Eigen::Vector3d(0.0, 0.0, kGravityMps2);
  return q_body_to_enu.conjugate() * f_enu;
}

void FlightTrajectory::Profile::eval(double t, double& x, double& xd) const {
  x = initial;
  xd = 0.0;
  for (const Step& st : steps) {
    double s = (t - st.start_s) / st.length_s;
    if (s <= 0.0) continue;
    if (s >= 1.0) { x += st.delta; continue; }
    x += st.delta * s7(s);
    xd += st.delta * s7d(s) / st.length_s;
  }
}

double FlightTrajectory::Profile::integral(double t) const {
  double sum = initial * t;
  for (const Step& st : steps) {
    double s = (t - st.start_s) / st.length_s;
    if (s <= 0.0) continue;
    double is = s >= 1.0 ? 0.5 + (s - 1.0) : s7i(s);
    sum += st.delta * st.length_s * is;
  }
  return sum;
}

FlightTrajectory::FlightTrajectory(const FlightConfig& config) {
  plan(config);
  buildPositionTable();
}

void FlightTrajectory::plan(const FlightConfig& c) {
  const double ramp_turn_s = 1.5;
  const double flare_s = 3.0, rollout_s = 8.0;
  const double fixed_before = c.ground_still_s + 7.0 + 2.0 + c.climb_s + 4.0;
  const double fixed_after = c.descent_s + rollout_s + c.final_still_s;
  const double min_cruise_s = 8.0;
  if (!(c.duration_s >= fixed_before + fixed_after + min_cruise_s))
    throw std::invalid_argument("flight duration " + std::to_string(c.duration_s) +
                                " s is too short: at least " +
                                std::to_string(fixed_before + fixed_after + min_cruise_s) +
                                " s are needed for take-off, climb, one leg and landing");
  if (c.ground_still_s < 0.5 || c.descent_s < 8.0 || c.leg_s < 2.0)
    throw std::invalid_argument("flight phases too short (ground_still_s >= 0.5, descent_s >= 8, leg_s >= 2)");

  duration_s_ = c.duration_s;
  initial_yaw_rad_ = c.initial_yaw_rad;
  speed_ = Profile();
  yaw_rate_ = Profile();
  gamma_ = Profile();

  auto turn_rate = [](double bank_rad, double v) { return kGravityMps2 * std::tan(bank_rad) / v; };
  // A turn of `angle` (signed, left positive) at bank: ramp, hold, ramp. Returns its length.
  auto add_turn = [&](double start, double angle, double bank_rad, double v) {
    double rate = turn_rate(bank_rad, v);
    double hold = std::fabs(angle) / rate - ramp_turn_s;
    if (hold < 0.0) hold = 0.0;
    double signed_rate = angle > 0 ? rate : -rate;
    // heading change = rate * (ramp + hold); adjust the rate so it is exact
    signed_rate = angle / (ramp_turn_s + hold);
    yaw_rate_.steps.push_back({start, ramp_turn_s, signed_rate});
    yaw_rate_.steps.push_back({start + ramp_turn_s + hold, ramp_turn_s, -signed_rate});
    return 2.0 * ramp_turn_s + hold;
  };

  double t = c.ground_still_s;
  takeoff_start_s_ = t;
  speed_.steps.push_back({t, 7.0, c.takeoff_speed_mps});
  t += 7.0;
  const double rotate_s = t;
  gamma_.steps.push_back({t, 2.0, c.climb_angle_rad});
  speed_.steps.push_back({t, 4.0, c.climb_speed_mps - c.takeoff_speed_mps});
  // a gentle climbing turn of 90 deg left at 20 deg bank
  if (c.climb_s > 14.0) add_turn(t + 6.0, M_PI / 2.0, 20.0 * M_PI / 180.0, c.climb_speed_mps);
  t += 2.0 + c.climb_s;
  gamma_.steps.push_back({t, 3.0, -c.climb_angle_rad});
  speed_.steps.push_back({t, 4.0, c.cruise_speed_mps - c.climb_speed_mps});
  t += 4.0;
  (void)rotate_s;

  // Cruise: legs and left turns of 180 deg (circuits), speeds and banks cycling.
  const double cruise_end = duration_s_ - fixed_after;
  const double leg_speeds[] = {18.0, 15.0, 19.5, 14.0, 17.0, 12.5, 20.0, 16.0};
  const double banks_deg[] = {25.0, 35.0, 20.0, 30.0};
  double v = c.cruise_speed_mps;
  int i = 0;
  int gamma_sign = 1;
  while (true) {
    double leg = c.leg_s;
    double next_v = leg_speeds[i % 8];
    double bank = banks_deg[i % 4] * M_PI / 180.0;
    double rate = turn_rate(bank, next_v);
    auto turn_length = [&](double angle) { return 2.0 * ramp_turn_s + std::max(0.0, angle / rate - ramp_turn_s); };
    // an S-turn: 90 deg right, then 270 deg left (the same heading change as a circuit turn)
    const bool s_turn = c.s_turns && i % 3 == 2;
    double turn_len = s_turn ? turn_length(M_PI / 2.0) + turn_length(1.5 * M_PI) : turn_length(M_PI);
    if (t + leg + turn_len + 4.0 > cruise_end) break;
    speed_.steps.push_back({t, std::min(4.0, leg), next_v - v});
    v = next_v;
    if (i % 3 == 1 && leg >= 6.0) {  // a gentle altitude change on some legs
      double dg = gamma_sign * 0.05;
      gamma_.steps.push_back({t + 0.5, 2.0, dg});
      gamma_.steps.push_back({t + leg - 2.5, 2.0, -dg});
      gamma_sign = -gamma_sign;
    }
    t += leg;
    if (s_turn) {
      t += add_turn(t, -M_PI / 2.0, bank, v);
      t += add_turn(t, 1.5 * M_PI, bank, v);
    } else {
      t += add_turn(t, M_PI, bank, v);
    }
    ++i;
  }
  // final leg to the descent, slowing to the landing speed
  {
    double leg = cruise_end - t;
    speed_.steps.push_back({t, std::min(4.0, leg), c.landing_speed_mps - v});
    t = cruise_end;
  }

  // Descent with a solved angle, flare, touchdown, roll-out.
  descent_step_index_ = gamma_.steps.size();
  gamma_.steps.push_back({cruise_end, 3.0, -0.1});
  flare_step_index_ = gamma_.steps.size();
  const double touchdown = cruise_end + c.descent_s;
  gamma_.steps.push_back({touchdown - flare_s, flare_s, 0.1});
  speed_.steps.push_back({touchdown, rollout_s, -c.landing_speed_mps});
  landed_still_s_ = touchdown + rollout_s;

  // Altitude at the start of the descent: integrate up to cruise_end (descent steps
  // do not act before it).
  auto integrate_vz = [&](double t0, double t1) {
    double sum = 0.0;
    const double h = kTableStep_s;
    for (double a = t0; a < t1 - 1e-12; a += h) {
      double b = std::min(a + h, t1);
      double mid = 0.5 * (a + b), half = 0.5 * (b - a);
      for (int k = 0; k < 5; ++k) sum += kGlW[k] * half * velocityAt(mid + half * kGlX[k]).z();
    }
    return sum;
  };
  const double z_start = integrate_vz(0.0, cruise_end);
  if (z_start < 5.0) throw std::invalid_argument("flight plan does not climb (check climb parameters)");
  // Secant on the descent angle so that z(touchdown) = 0.
  auto z_end = [&](double g) {
    gamma_.steps[descent_step_index_].delta = g;
    gamma_.steps[flare_step_index_].delta = -g;
    return z_start + integrate_vz(cruise_end, touchdown);
  };
  double g0 = -std::asin(std::min(0.9, z_start / (c.landing_speed_mps * (c.descent_s - 3.0))));
  double g1 = g0 * 1.05;
  double f0 = z_end(g0), f1 = z_end(g1);
  for (int it = 0; it < 30 && std::fabs(f1) > 1e-9; ++it) {
    double g2 = g1 - f1 * (g1 - g0) / (f1 - f0);
    g0 = g1; f0 = f1;
    g1 = g2; f1 = z_end(g1);
  }
  if (std::fabs(f1) > 1e-6) throw std::runtime_error("flight plan: landing solver did not converge");
  descent_angle_rad_ = g1;
}

void FlightTrajectory::kinematics(double t, Eigen::Vector3d& v, Eigen::Vector3d& a) const {
  double V, Vd, r, rd, g, gd;
  speed_.eval(t, V, Vd);
  yaw_rate_.eval(t, r, rd);
  gamma_.eval(t, g, gd);
  double psi = initial_yaw_rad_ + yaw_rate_.integral(t);
  Eigen::Vector3d d = direction(psi, g);
  Eigen::Vector3d d_psi(-std::cos(g) * std::sin(psi), std::cos(g) * std::cos(psi), 0.0);
  Eigen::Vector3d d_gamma(-std::sin(g) * std::cos(psi), -std::sin(g) * std::sin(psi), std::cos(g));
  v = V * d;
  a = Vd * d + V * (r * d_psi + gd * d_gamma);
}

Eigen::Vector3d FlightTrajectory::velocityAt(double t) const {
  double V, Vd, g, gd;
  speed_.eval(t, V, Vd);
  gamma_.eval(t, g, gd);
  double psi = initial_yaw_rad_ + yaw_rate_.integral(t);
  return V * direction(psi, g);
}

Eigen::Matrix3d FlightTrajectory::attitudeAt(double t) const {
  Eigen::Vector3d v, a;
  kinematics(t, v, a);
  double g, gd;
  gamma_.eval(t, g, gd);
  double psi = initial_yaw_rad_ + yaw_rate_.integral(t);
  Eigen::Vector3d x = direction(psi, g);
  Eigen::Vector3d f = a + Eigen::Vector3d(0.0, 0.0, kGravityMps2);
  Eigen::Vector3d z = f - f.dot(x) * x;
  z.normalize();
  Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

Eigen::Vector3d FlightTrajectory::omegaAt(double t) const {
  const double h = 1e-4;
  return vee(attitudeAt(t - h).transpose() * attitudeAt(t + h)) / (2.0 * h);
}

void FlightTrajectory::buildPositionTable() {
  const size_t n = static_cast<size_t>(std::ceil((duration_s_ + 1.0) / kTableStep_s)) + 1;
  position_table_.assign(n, Eigen::Vector3d::Zero());
  for (size_t k = 1; k < n; ++k) {
    double a = (k - 1) * kTableStep_s;
    double mid = a + 0.5 * kTableStep_s, half = 0.5 * kTableStep_s;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int j = 0; j < 5; ++j) sum += kGlW[j] * half * velocityAt(mid + half * kGlX[j]);
    position_table_[k] = position_table_[k - 1] + sum;
  }
}

VehicleState FlightTrajectory::stateAt(double t_s) const {
  double t = std::min(std::max(t_s, 0.0), duration_s_);
  VehicleState s;
  s.t_s = t_s;
  size_t k = static_cast<size_t>(t / kTableStep_s);
  if (k >= position_table_.size() - 1) k = position_table_.size() - 2;
  double a = k * kTableStep_s;
  Eigen::Vector3d p = position_table_[k];
  if (t > a) {
    double mid = 0.5 * (a + t), half = 0.5 * (t - a);
    for (int j = 0; j < 5; ++j) p += kGlW[j] * half * velocityAt(mid + half * kGlX[j]);
  }
  s.position_enu_m = p;
  kinematics(t, s.velocity_enu_mps, s.accel_enu_mps2);
  s.q_body_to_enu = Eigen::Quaterniond(attitudeAt(t));
  s.q_body_to_enu.normalize();
  s.omega_body_radps = omegaAt(t);
  const double h2 = 1e-3;
  s.omega_dot_body_radps2 = (omegaAt(t + h2) - omegaAt(t - h2)) / (2.0 * h2);
  s.on_ground = (t < takeoff_start_s_ + 7.5 || t > landed_still_s_ - 8.0) && p.z() < 0.05;
  return s;
}

}  // namespace sim
}  // namespace imu_board
