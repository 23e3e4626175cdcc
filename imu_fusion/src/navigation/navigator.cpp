#include "imu_fusion/navigation/navigator.h"

#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>

namespace imu_fusion {
namespace navigation {

namespace {

bool finiteMat(const Mat3& m) { return m.allFinite(); }

double chiSquareQuantile(double p, int dof) {
  p = std::min(std::max(p, 0.5), 1.0 - 1e-12);
  return boost::math::quantile(boost::math::chi_squared(dof), p);
}

/// Row Jacobian of a yaw (about world z) with respect to the body-frame attitude error:
/// a world-z rotation by e changes any yaw by exactly e, and dtheta_world = R dtheta_body.
Eigen::Matrix<double, 1, kErrorStates> yawJacobian(const Quat& q) {
  Eigen::Matrix<double, 1, kErrorStates> H = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  H.block<1, 3>(0, ErrorStateFilter::kAtt) = q.toRotationMatrix().row(2);
  return H;
}

/// Attitude from the specific force (up) and the magnetic field (north), both in body.
Quat attitudeFromAccelMag(const Vec3& f_body, const Vec3* m_body, double declination_rad) {
  const Vec3 up = f_body.normalized();
  Vec3 east;
  if (m_body && m_body->cross(up).norm() > 1e-3 * m_body->norm()) {
    east = m_body->cross(up).normalized();
  } else {
    // No field: any east perpendicular to up (yaw arbitrary, its variance says so).
    east = Vec3::UnitY().cross(up);
    if (east.norm() < 1e-3) east = Vec3::UnitZ().cross(up);
    east.normalize();
  }
  const Vec3 north = up.cross(east);
  Mat3 R_world_body;  // rows: world axes in body coordinates
  R_world_body.row(0) = east.transpose();
  R_world_body.row(1) = north.transpose();
  R_world_body.row(2) = up.transpose();
  Quat q(R_world_body);
  // Magnetic north lies `declination` east of true north.
  if (m_body) q = Quat(Eigen::AngleAxisd(-declination_rad, Vec3::UnitZ())) * q;
  return q.normalized();
}

}  // namespace

Mat3 NavOutput::attitudeCovarianceWorld() const {
  const Mat3 R = state.orientation.toRotationMatrix();
  return R * covariance.block<3, 3>(6, 6) * R.transpose();
}

Vec3 NavOutput::linearAccelerationBody() const {
  // a = f + R' g: the specific force less the (body-frame) gravity reaction.
  return specific_force_body_mps2 + state.orientation.conjugate() * Vec3(0.0, 0.0, -gravity_mps2);
}

Mat3 NavOutput::linearAccelerationCovariance(double noise_variance_mps2_2) const {
  // Jacobian of a with respect to the error state [dtheta, db_a]: [ [R' g]x, -I ].
  const Vec3 g_body = state.orientation.conjugate() * Vec3(0.0, 0.0, -gravity_mps2);
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() = skew(g_body);
  J.rightCols<3>() = -Mat3::Identity();
  Eigen::Matrix<double, 6, 6> P;
  P.block<3, 3>(0, 0) = covariance.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt);
  P.block<3, 3>(0, 3) = covariance.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAccelBias);
  P.block<3, 3>(3, 0) = covariance.block<3, 3>(ErrorStateFilter::kAccelBias, ErrorStateFilter::kAtt);
  P.block<3, 3>(3, 3) = covariance.block<3, 3>(ErrorStateFilter::kAccelBias, ErrorStateFilter::kAccelBias);
  // Propagated covariance, plus the sample's own noise; symmetrised against rounding.
  const Mat3 C = J * P * J.transpose() + Mat3::Identity() * std::max(0.0, noise_variance_mps2_2);
  return 0.5 * (C + C.transpose());
}

Navigator::Navigator(const NavigatorConfig& config) {
  setConfig(config);
  reset();
}

void Navigator::setConfig(const NavigatorConfig& config) {
  cfg_ = config;
  cfg_.body_from_imu.normalize();
  gate1_ = chiSquareQuantile(cfg_.gate_probability, 1);
  gate2_ = chiSquareQuantile(cfg_.gate_probability, 2);
  gate3_ = chiSquareQuantile(cfg_.gate_probability, 3);
  filter_.setProcessNoise(cfg_.process_noise);
  filter_.setCovarianceInterval(cfg_.covariance_rate_hz > 0.0 ? 1.0 / cfg_.covariance_rate_hz : 0.0);
  filter_.setGravity(cfg_.gravity_from_latitude && datum_.isSet() ? datum_.normalGravityMps2() : cfg_.gravity_mps2);
}

void Navigator::reset() {
  ++resets_;
  phase_ = NavPhase::kWaitingForAttitude;
  datum_.clear();
  if (cfg_.datum_fixed) datum_.set(cfg_.datum_latitude_deg, cfg_.datum_longitude_deg, cfg_.datum_altitude_m);
  filter_.setGravity(cfg_.gravity_from_latitude && datum_.isSet() ? datum_.normalGravityMps2() : cfg_.gravity_mps2);
  naive_.clear();
  have_imu_t_ = false;
  last_imu_dt_s_ = 0.0;
  have_prev_rate_ = false;
  angular_accel_body_rps2_.setZero();
  window_n_ = 0;
  attitude_ready_ = false;
  init_yaw_known_ = false;
  init_bias_known_ = false;
  at_rest_ = false;
  have_mag_ = false;
  mag_reference_t_ = 0.0;
  last_mag_update_t_s_ = -1e300;
  have_gps_vel_ = false;
  last_orientation_update_t_s_ = -1e300;
  last_gps_accepted_t_s_ = -1.0;
  gps_consecutive_rejections_ = 0;
  baro_offset_known_ = false;
  baro_consecutive_rejections_ = 0;
  takeoff_level_used_ = false;
  level_set_ = false;
  level_variance_m2_ = 0.0;
  history_.clear();
}

double Navigator::historyLength() const {
  // A measurement may be max_measurement_age_s old on arrival and describe an instant
  // gps_delay_s before its stamp.
  return std::max(0.0, cfg_.gps_delay_s) + cfg_.max_measurement_age_s;
}

void Navigator::recordHistory() {
  const NominalState& x = filter_.state();
  PastState s;
  s.t_s = last_imu_t_s_;
  s.position_m = x.position_m;
  s.velocity_mps = x.velocity_mps;
  s.orientation = x.orientation;
  s.angular_rate_body_rps = filter_.lastAngularRate();
  history_.push_back(s);
  const double keep_from = last_imu_t_s_ - historyLength();
  while (history_.size() > 2 && history_[1].t_s <= keep_from) history_.pop_front();
  while (history_.size() > kMaxHistory) history_.pop_front();
}

Navigator::PastState Navigator::stateAt(double t_s, double* lag_s) const {
  PastState now;
  now.t_s = last_imu_t_s_;
  now.position_m = filter_.state().position_m;
  now.velocity_mps = filter_.state().velocity_mps;
  now.orientation = filter_.state().orientation;
  now.angular_rate_body_rps = filter_.lastAngularRate();
  *lag_s = 0.0;
  if (history_.empty() || t_s >= history_.back().t_s) return now;
  if (t_s <= history_.front().t_s) {
    *lag_s = last_imu_t_s_ - history_.front().t_s;
    return history_.front();
  }
  // First entry after t_s (the deque is in time order).
  const auto it = std::upper_bound(history_.begin(), history_.end(), t_s,
                                   [](double t, const PastState& e) { return t < e.t_s; });
  const PastState& b = *it;
  const PastState& a = *(it - 1);
  const double span = b.t_s - a.t_s;
  const double u = span > 0.0 ? (t_s - a.t_s) / span : 1.0;
  PastState s;
  s.t_s = t_s;
  s.position_m = a.position_m + u * (b.position_m - a.position_m);
  s.velocity_mps = a.velocity_mps + u * (b.velocity_mps - a.velocity_mps);
  s.orientation = a.orientation.slerp(u, b.orientation).normalized();
  s.angular_rate_body_rps = a.angular_rate_body_rps + u * (b.angular_rate_body_rps - a.angular_rate_body_rps);
  *lag_s = last_imu_t_s_ - t_s;
  return s;
}

bool Navigator::measurementTimeOk(double t_s) const {
  return std::fabs(t_s - last_imu_t_s_) <= cfg_.max_measurement_age_s;
}

Vec3 Navigator::removeLeverArm(const Vec3& f_body, const Vec3& w_body, double dt) {
  const Vec3 w = running() ? Vec3(w_body - filter_.state().gyro_bias_rps) : w_body;
  if (have_prev_rate_ && dt > 0.0) {
    const Vec3 raw = (w - prev_rate_body_rps_) / dt;
    const double alpha = dt / (cfg_.angular_accel_time_constant_s + dt);
    angular_accel_body_rps2_ += alpha * (raw - angular_accel_body_rps2_);
  }
  prev_rate_body_rps_ = w;
  have_prev_rate_ = true;
  const Vec3 r = cfg_.body_from_imu * cfg_.accel_lever_arm_m;
  // The accelerometer at r sees f_centre + w x (w x r) + wdot x r.
  return f_body - (w.cross(w.cross(r)) + angular_accel_body_rps2_.cross(r));
}

void Navigator::accumulateInitWindow(const Vec3& f, const Vec3& w, double t) {
  if (window_n_ == 0) {
    window_start_t_s_ = t;
    window_f_sum_.setZero();
    window_f_sq_.setZero();
    window_w_sum_.setZero();
    window_w_sq_.setZero();
  }
  ++window_n_;
  window_f_sum_ += f;
  window_f_sq_ += f.cwiseProduct(f);
  window_w_sum_ += w;
  window_w_sq_ += w.cwiseProduct(w);
  if (t - window_start_t_s_ < cfg_.init_window_s || window_n_ < 5) return;

  const double n = window_n_;
  const Vec3 f_mean = window_f_sum_ / n, w_mean = window_w_sum_ / n;
  const Vec3 f_var = (window_f_sq_ / n - f_mean.cwiseProduct(f_mean)).cwiseMax(0.0);
  const Vec3 w_var = (window_w_sq_ / n - w_mean.cwiseProduct(w_mean)).cwiseMax(0.0);
  window_n_ = 0;  // the next window starts with the next sample
  if (f_mean.norm() < 0.5 * filter_.gravity() || f_mean.norm() > 1.5 * filter_.gravity()) return;
  at_rest_ = std::sqrt(w_var.maxCoeff()) < cfg_.init_rest_max_gyro_std_rps &&
             std::sqrt(f_var.maxCoeff()) < cfg_.init_rest_max_accel_std_mps2;
  const bool mag_ok = cfg_.use_mag && have_mag_ && std::fabs(last_mag_t_s_ - t) < 1.0;
  init_orientation_ = attitudeFromAccelMag(f_mean, mag_ok ? &last_mag_body_t_ : nullptr, cfg_.declination_rad);
  init_yaw_known_ = mag_ok;
  if (mag_ok) mag_reference_t_ = last_mag_body_t_.norm();
  init_bias_known_ = at_rest_;
  if (at_rest_) {
    init_gyro_bias_rps_ = w_mean;
    // Standard error of the mean, plus a floor for the turn of the earth (15 deg/h).
    init_gyro_bias_var_ = w_var.maxCoeff() / n + 7.3e-5 * 7.3e-5;
  }
  attitude_ready_ = true;
  if (phase_ == NavPhase::kWaitingForAttitude) phase_ = NavPhase::kWaitingForGps;
}

Mat3 Navigator::gpsCovariance(const GpsFix& f) const {
  Mat3 R;
  if (f.covariance_known) {
    R = 0.5 * (f.covariance_enu_m2 + f.covariance_enu_m2.transpose());
  } else {
    R = Mat3::Identity() * cfg_.gps_default_stddev_m * cfg_.gps_default_stddev_m;
  }
  const double fh = cfg_.gps_horizontal_stddev_floor_m * cfg_.gps_horizontal_stddev_floor_m;
  const double fv = cfg_.gps_vertical_stddev_floor_m * cfg_.gps_vertical_stddev_floor_m;
  R(0, 0) = std::max(R(0, 0), fh);
  R(1, 1) = std::max(R(1, 1), fh);
  R(2, 2) = std::max(R(2, 2), fv);
  return R;
}

void Navigator::tryInitialise(const GpsFix* fix) {
  if (!attitude_ready_ || !fix) return;
  const Quat q = init_orientation_;
  const Mat3 R = q.toRotationMatrix();
  NominalState x;
  x.orientation = q;
  x.position_m = datum_.toEnu(fix->latitude_deg, fix->longitude_deg, fix->altitude_m) - R * cfg_.gps_antenna_lever_arm_m;
  double vel_var = cfg_.init_velocity_stddev_mps * cfg_.init_velocity_stddev_mps;
  if (have_gps_vel_ && std::fabs(last_gps_vel_t_s_ - last_imu_t_s_) < 1.0) {
    x.velocity_mps = last_gps_vel_mps_;
    vel_var = cfg_.gps_velocity_stddev_mps * cfg_.gps_velocity_stddev_mps;
  } else if (at_rest_) {
    vel_var = 0.05 * 0.05;
  }
  x.gyro_bias_rps = init_bias_known_ ? init_gyro_bias_rps_ : Vec3::Zero();

  ErrorCovariance P = ErrorCovariance::Zero();
  P.block<3, 3>(ErrorStateFilter::kPos, ErrorStateFilter::kPos) = gpsCovariance(*fix);
  P.block<3, 3>(ErrorStateFilter::kVel, ErrorStateFilter::kVel) = Mat3::Identity() * vel_var;
  const double yaw_sd = init_yaw_known_ ? cfg_.init_yaw_stddev_rad : M_PI;
  Mat3 P_att_world = Mat3::Zero();
  P_att_world(0, 0) = P_att_world(1, 1) = cfg_.init_tilt_stddev_rad * cfg_.init_tilt_stddev_rad;
  P_att_world(2, 2) = yaw_sd * yaw_sd;
  P.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) = R.transpose() * P_att_world * R;
  const double bg_var = init_bias_known_ ? init_gyro_bias_var_ : cfg_.init_gyro_bias_stddev_rps * cfg_.init_gyro_bias_stddev_rps;
  P.block<3, 3>(ErrorStateFilter::kGyroBias, ErrorStateFilter::kGyroBias) = Mat3::Identity() * bg_var;
  P.block<3, 3>(ErrorStateFilter::kAccelBias, ErrorStateFilter::kAccelBias) =
      Mat3::Identity() * cfg_.init_accel_bias_stddev_mps2 * cfg_.init_accel_bias_stddev_mps2;
  P(ErrorStateFilter::kBaroBias, ErrorStateFilter::kBaroBias) = 1.0;  // re-seeded by the first baro sample
  // The first fix's correlated error: never more than its reported total less the white
  // floor (a model sigma above what the receiver reports would make P indefinite).
  const Mat3 R_fix = gpsCovariance(*fix);
  const double gh = cfg_.process_noise.gps_bias_stddev_h_m, gv = cfg_.process_noise.gps_bias_stddev_v_m;
  const double fh2 = cfg_.gps_horizontal_stddev_floor_m * cfg_.gps_horizontal_stddev_floor_m;
  const double fv2 = cfg_.gps_vertical_stddev_floor_m * cfg_.gps_vertical_stddev_floor_m;
  const double gh2 = std::max(0.0, std::min(gh * gh, std::min(R_fix(0, 0), R_fix(1, 1)) - fh2));
  const double gv2 = std::max(0.0, std::min(gv * gv, R_fix(2, 2) - fv2));
  P.block<3, 3>(ErrorStateFilter::kGpsBias, ErrorStateFilter::kGpsBias) = Vec3(gh2, gh2, gv2).asDiagonal();
  // The first fix's own correlated error is part of the position uncertainty.
  P.block<3, 3>(ErrorStateFilter::kPos, ErrorStateFilter::kGpsBias) = -P.block<3, 3>(ErrorStateFilter::kGpsBias, ErrorStateFilter::kGpsBias);
  P.block<3, 3>(ErrorStateFilter::kGpsBias, ErrorStateFilter::kPos) = -P.block<3, 3>(ErrorStateFilter::kGpsBias, ErrorStateFilter::kGpsBias);
  takeoff_level_used_ = std::isfinite(cfg_.takeoff_altitude_m) && datum_.isSet();
  if (takeoff_level_used_) {
    // Known take-off height: the position's up is that, and what the fix reads above it
    // is the GPS's own (correlated) error, not the aircraft's.
    const double z0 = cfg_.takeoff_altitude_m - datum_.altitudeM();
    const double sd = cfg_.takeoff_altitude_stddev_m;
    constexpr int kZ = ErrorStateFilter::kPos + 2, kG = ErrorStateFilter::kGpsBias + 2;
    x.gps_bias_m.z() = x.position_m.z() - z0;
    x.position_m.z() = z0;
    const double fix_var = P(kZ, kZ);
    P.row(kZ).setZero();
    P.col(kZ).setZero();
    P.row(kG).setZero();
    P.col(kG).setZero();
    P(kZ, kZ) = sd * sd;
    P(kG, kG) = fix_var + sd * sd;
  }
  filter_.initialise(x, P);
  history_.clear();
  odom_.reset(x.position_m);
  naive_.reset(x.position_m, x.velocity_mps);
  baro_offset_known_ = false;
  baro_consecutive_rejections_ = 0;
  level_set_ = false;
  level_variance_m2_ = 0.0;
  gps_consecutive_rejections_ = 0;
  last_gps_accepted_t_s_ = fix->t_s;
  phase_ = NavPhase::kRunning;
}

template <int M>
UpdateOutcome Navigator::runUpdate(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, kErrorStates>& H,
                                   const Eigen::Matrix<double, M, M>& R, double gate) {
  odom_.noteYawBeforeUpdate(filter_.state().orientation);
  const NominalState before = filter_.state();
  const UpdateOutcome out = filter_.update<M>(y, H, R, gate);
  odom_.noteYawAfterUpdate(filter_.state().orientation);
  if (out.accepted && !history_.empty()) {
    // The correction applies to the recent past as well: without this, a delayed
    // measurement arriving after another update would be compared with a trajectory
    // that still carries the error the first one removed.
    const NominalState& after = filter_.state();
    const Vec3 dp = after.position_m - before.position_m;
    const Vec3 dv = after.velocity_mps - before.velocity_mps;
    const Quat dq = (before.orientation.conjugate() * after.orientation).normalized();  // body-frame correction
    for (PastState& e : history_) {
      e.position_m += dp;
      e.velocity_mps += dv;
      e.orientation = (e.orientation * dq).normalized();
    }
  }
  return out;
}

InputResult Navigator::addImu(const ImuSample& s) {
  if (!std::isfinite(s.t_s) || !s.accel_mps2.allFinite() || !s.gyro_rps.allFinite() ||
      (s.has_orientation && !s.orientation_world_imu.coeffs().allFinite())) {
    return record(Sensor::kImu, InputResult::kRejectedNotFinite);
  }
  if (s.has_orientation && std::fabs(s.orientation_world_imu.norm() - 1.0) > 0.1) {
    return record(Sensor::kImu, InputResult::kRejectedNotFinite);
  }
  // Exactly zero on all three axes is a sensor that stopped answering (a bus fault), not
  // a free fall, whose noise never cancels on every axis; an axis at full scale is
  // clipped. Integrating either would throw the solution off by g t^2 / 2 and more
  // before the next fix could stop it: the sample is dropped, the gap bridged.
  if (s.accel_mps2.squaredNorm() == 0.0 ||
      (cfg_.accel_clip_mps2 > 0.0 && s.accel_mps2.cwiseAbs().maxCoeff() >= cfg_.accel_clip_mps2)) {
    return record(Sensor::kImu, InputResult::kRejectedImplausible);
  }
  double dt = 0.0;
  if (have_imu_t_) {
    dt = s.t_s - last_imu_t_s_;
    if (dt <= 0.0) {
      if (-dt >= cfg_.time_jump_back_s) {
        reset();
        record(Sensor::kImu, InputResult::kResetTimeJumpBack);
        // The sample itself opens the new session.
        addImu(s);
        return InputResult::kResetTimeJumpBack;
      }
      return record(Sensor::kImu, InputResult::kRejectedOutOfOrder);
    }
  }
  have_imu_t_ = true;
  last_imu_t_s_ = s.t_s;
  if (dt > 0.0 && dt <= cfg_.max_imu_dt_s) last_imu_dt_s_ = dt;

  const Vec3 f_body_raw = cfg_.body_from_imu * s.accel_mps2;
  const Vec3 w_body = cfg_.body_from_imu * s.gyro_rps;
  const bool gap = dt > cfg_.max_imu_dt_s;
  if (gap) have_prev_rate_ = false;  // no angular acceleration across a gap
  const Vec3 f_body = removeLeverArm(f_body_raw, w_body, gap ? 0.0 : dt);

  Quat q_world_body_meas = Quat::Identity();
  if (s.has_orientation) {
    q_world_body_meas = Quat(Eigen::AngleAxisd(cfg_.orientation_yaw_offset_rad, Vec3::UnitZ())) *
                        s.orientation_world_imu.normalized() * cfg_.body_from_imu.conjugate();
    q_world_body_meas.normalize();
  }

  if (phase_ != NavPhase::kRunning) {
    if (s.has_orientation && cfg_.use_orientation) {
      init_orientation_ = q_world_body_meas;
      init_yaw_known_ = true;
      attitude_ready_ = true;
      if (phase_ == NavPhase::kWaitingForAttitude) phase_ = NavPhase::kWaitingForGps;
      // The rest window still runs for the gyro bias.
      accumulateInitWindow(f_body, w_body, s.t_s);
      init_orientation_ = q_world_body_meas;
      init_yaw_known_ = true;
    } else {
      accumulateInitWindow(f_body, w_body, s.t_s);
    }
    return record(Sensor::kImu, InputResult::kUsedForInit);
  }

  InputResult result = InputResult::kAccepted;
  if (gap) {
    filter_.bridgeGap(dt);
    odom_.integrate(filter_.state().velocity_mps, dt);
    history_.clear();  // nothing is known about the motion inside the gap
    result = InputResult::kGapBridged;
  } else {
    filter_.predict(f_body, w_body, dt);
    odom_.integrate(filter_.state().velocity_mps, dt);
    naive_.step(filter_.state().orientation, f_body, filter_.gravity(), dt);
  }
  recordHistory();
  record(Sensor::kImu, result);

  if (s.has_orientation) {
    if (!cfg_.use_orientation) {
      record(Sensor::kOrientation, InputResult::kRejectedDisabled);
    } else if (s.t_s - last_orientation_update_t_s_ < cfg_.orientation_update_period_s) {
      record(Sensor::kOrientation, InputResult::kDecimated);
    } else {
      last_orientation_update_t_s_ = s.t_s;
      double var = s.orientation_variance_rad2 > 0.0
                       ? s.orientation_variance_rad2
                       : cfg_.orientation_default_stddev_rad * cfg_.orientation_default_stddev_rad;
      var = std::max(var, cfg_.orientation_stddev_floor_rad * cfg_.orientation_stddev_floor_rad);
      const Vec3 y = quatLog(filter_.state().orientation.conjugate() * q_world_body_meas);
      Eigen::Matrix<double, 3, kErrorStates> H = Eigen::Matrix<double, 3, kErrorStates>::Zero();
      H.block<3, 3>(0, ErrorStateFilter::kAtt).setIdentity();
      const UpdateOutcome o = runUpdate<3>(y, H, Mat3::Identity() * var, gate3_);
      record(Sensor::kOrientation, o.numerical_failure ? InputResult::kRejectedNumerical
                                   : o.accepted        ? InputResult::kAccepted
                                                       : InputResult::kRejectedGate);
    }
  }
  return result;
}

InputResult Navigator::addGpsFix(const GpsFix& f) {
  if (!std::isfinite(f.t_s) || !std::isfinite(f.latitude_deg) || !std::isfinite(f.longitude_deg) ||
      !std::isfinite(f.altitude_m) || (f.covariance_known && !finiteMat(f.covariance_enu_m2))) {
    return record(Sensor::kGpsFix, InputResult::kRejectedNotFinite);
  }
  if (!f.has_fix) return record(Sensor::kGpsFix, InputResult::kRejectedNoFix);
  if (std::fabs(f.latitude_deg) > 90.0 || std::fabs(f.longitude_deg) > 360.0 || std::fabs(f.altitude_m) > 1.0e5) {
    return record(Sensor::kGpsFix, InputResult::kRejectedNotFinite);
  }
  if (f.covariance_known &&
      (f.covariance_enu_m2(0, 0) <= 0.0 || f.covariance_enu_m2(1, 1) <= 0.0 || f.covariance_enu_m2(2, 2) <= 0.0)) {
    return record(Sensor::kGpsFix, InputResult::kRejectedBadCovariance);
  }
  if (!have_imu_t_ || !measurementTimeOk(f.t_s)) return record(Sensor::kGpsFix, InputResult::kRejectedStale);
  if (!datum_.isSet()) {
    datum_.set(f.latitude_deg, f.longitude_deg, f.altitude_m);
    if (cfg_.gravity_from_latitude) filter_.setGravity(datum_.normalGravityMps2());
  }
  if (phase_ != NavPhase::kRunning) {
    if (!attitude_ready_) return record(Sensor::kGpsFix, InputResult::kWaitingForInit);
    tryInitialise(&f);
    return record(Sensor::kGpsFix, InputResult::kUsedForInit);
  }

  const Vec3 z = datum_.toEnu(f.latitude_deg, f.longitude_deg, f.altitude_m);
  const Mat3 R_total = gpsCovariance(f);
  // The fix covariance is the total error; its slowly varying part is the GPS-error
  // state, the rest is white (never below the floors).
  Mat3 Rm = R_total;
  const double gh = cfg_.process_noise.gps_bias_stddev_h_m, gv = cfg_.process_noise.gps_bias_stddev_v_m;
  const double fh = cfg_.gps_horizontal_stddev_floor_m, fv = cfg_.gps_vertical_stddev_floor_m;
  Rm(0, 0) = std::max(R_total(0, 0) - gh * gh, fh * fh);
  Rm(1, 1) = std::max(R_total(1, 1) - gh * gh, fh * fh);
  Rm(2, 2) = std::max(R_total(2, 2) - gv * gv, fv * fv);
  if (!Rm.allFinite()) return record(Sensor::kGpsFix, InputResult::kRejectedBadCovariance);
  const NominalState& x = filter_.state();
  // The fix describes the epoch gps_delay_s before its stamp: compare it with the state
  // then. Its error then is the current error propagated back over the lag,
  // dp(t - lag) = dp(t) - lag dv(t) to first order, hence the velocity column of H.
  double lag = 0.0;
  const PastState past = stateAt(f.t_s - cfg_.gps_delay_s, &lag);
  const Mat3 Rb = past.orientation.toRotationMatrix();
  const Vec3 h = past.position_m + Rb * cfg_.gps_antenna_lever_arm_m + x.gps_bias_m;
  Eigen::Matrix<double, 3, kErrorStates> H = Eigen::Matrix<double, 3, kErrorStates>::Zero();
  H.block<3, 3>(0, ErrorStateFilter::kPos).setIdentity();
  H.block<3, 3>(0, ErrorStateFilter::kVel) = -lag * Mat3::Identity();
  H.block<3, 3>(0, ErrorStateFilter::kGpsBias).setIdentity();
  H.block<3, 3>(0, ErrorStateFilter::kAtt) = -Rb * skew(cfg_.gps_antenna_lever_arm_m);
  const UpdateOutcome o = runUpdate<3>(Vec3(z - h), H, Rm, gate3_);
  last_gps_d2_ = o.mahalanobis2;
  if (o.numerical_failure) return record(Sensor::kGpsFix, InputResult::kRejectedNumerical);
  if (!o.accepted) {
    if (++gps_consecutive_rejections_ < cfg_.gps_reacquire_after_rejections || cfg_.gps_reacquire_after_rejections <= 0) {
      return record(Sensor::kGpsFix, InputResult::kRejectedGate);
    }
    // The GPS has disagreed for long: trust it again rather than drift on forever.
    // Carried forward over the lag with the estimated motion.
    const Vec3 p = z - Rb * cfg_.gps_antenna_lever_arm_m + (x.position_m - past.position_m);
    // Position only: the velocity is kept by the GPS velocity updates (an old velocity
    // sample would be wrong in a turn).
    filter_.reseedPositionVelocity(p, R_total, nullptr, nullptr);
    history_.clear();
    gps_consecutive_rejections_ = 0;
    last_gps_accepted_t_s_ = f.t_s;
    return record(Sensor::kGpsFix, InputResult::kResetGpsReacquired);
  }
  gps_consecutive_rejections_ = 0;
  last_gps_accepted_t_s_ = f.t_s;
  // Enough fixes since the baro offset started: the level counts as set.
  if (baro_offset_known_ && !takeoff_level_used_ && !level_set_ && cfg_.baro_level_time_s > 0.0 &&
      f.t_s - level_start_t_s_ >= cfg_.baro_level_time_s) {
    level_variance_m2_ = filter_.settleBaroLevel(cfg_.baro_default_stddev_m * cfg_.baro_default_stddev_m);
    level_set_ = true;
  }
  return record(Sensor::kGpsFix, InputResult::kAccepted);
}

InputResult Navigator::updateYaw(double measured_yaw, double var, Sensor sensor, const Quat* q_then) {
  const Quat& q = filter_.state().orientation;
  // A delayed heading (GPS course) is compared with the yaw at its own instant.
  const double y = wrapAngle(measured_yaw - yawOf(q_then ? *q_then : q));
  const Eigen::Matrix<double, 1, kErrorStates> H = yawJacobian(q);
  const double P_yaw = (H * filter_.covariance() * H.transpose())(0, 0);
  if (P_yaw > 0.5 * 0.5) {
    // Yaw still unknown (no magnetometer at start): a linear update from +-180 deg would
    // be wrong, so take the measured yaw outright and continue from there.
    NominalState x = filter_.state();
    odom_.noteYawBeforeUpdate(x.orientation);
    x.orientation = (Quat(Eigen::AngleAxisd(y, Vec3::UnitZ())) * x.orientation).normalized();
    ErrorCovariance P = filter_.covariance();
    const Mat3 R = x.orientation.toRotationMatrix();
    Mat3 Pw = R * P.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) * R.transpose();
    Pw.row(2).setZero();
    Pw.col(2).setZero();
    Pw(2, 2) = var;
    // Velocity/attitude correlations built while the yaw was unknown are meaningless.
    P.block<3, kErrorStates>(ErrorStateFilter::kAtt, 0).setZero();
    P.block<kErrorStates, 3>(0, ErrorStateFilter::kAtt).setZero();
    P.block<3, 3>(ErrorStateFilter::kAtt, ErrorStateFilter::kAtt) = R.transpose() * Pw * R;
    filter_.initialise(x, P);
    history_.clear();  // the past attitude is as unknown as the present one was
    odom_.noteYawAfterUpdate(x.orientation);
    return record(sensor, InputResult::kAccepted);
  }
  const UpdateOutcome o = runUpdate<1>(Eigen::Matrix<double, 1, 1>(y), H, Eigen::Matrix<double, 1, 1>(var), gate1_);
  return record(sensor, o.numerical_failure ? InputResult::kRejectedNumerical
                        : o.accepted        ? InputResult::kAccepted
                                            : InputResult::kRejectedGate);
}

InputResult Navigator::addGpsVelocity(const GpsVelocity& v) {
  if (!std::isfinite(v.t_s) || !v.velocity_enu_mps.allFinite() || !std::isfinite(v.variance_m2ps2)) {
    return record(Sensor::kGpsVelocity, InputResult::kRejectedNotFinite);
  }
  if (v.velocity_enu_mps.norm() > 500.0) return record(Sensor::kGpsVelocity, InputResult::kRejectedNotFinite);
  if (!have_imu_t_ || !measurementTimeOk(v.t_s)) return record(Sensor::kGpsVelocity, InputResult::kRejectedStale);
  have_gps_vel_ = true;
  last_gps_vel_t_s_ = v.t_s;
  last_gps_vel_mps_ = v.velocity_enu_mps;
  if (!cfg_.use_gps_velocity) return record(Sensor::kGpsVelocity, InputResult::kRejectedDisabled);
  if (phase_ != NavPhase::kRunning) return record(Sensor::kGpsVelocity, InputResult::kWaitingForInit);

  double var = v.variance_m2ps2 > 0.0 ? v.variance_m2ps2 : cfg_.gps_velocity_stddev_mps * cfg_.gps_velocity_stddev_mps;
  var = std::max(var, cfg_.gps_velocity_stddev_floor_mps * cfg_.gps_velocity_stddev_floor_mps);
  // Same epoch as the fix: compare with the state gps_delay_s before the stamp. The
  // velocity error then is dv(t) - lag dv'(t), dv' = -R [f]x dtheta - R dba.
  double lag = 0.0;
  const PastState past = stateAt(v.t_s - cfg_.gps_delay_s, &lag);
  const Mat3 Rb = past.orientation.toRotationMatrix();
  // The antenna moves with w x l on top of the body velocity.
  const Vec3 h = past.velocity_mps + Rb * past.angular_rate_body_rps.cross(cfg_.gps_antenna_lever_arm_m);
  const Mat3 Rnow = filter_.state().orientation.toRotationMatrix();
  const Vec3 f_world = filter_.lastAccelerationWorld() - filter_.gravityVector();  // R f
  Eigen::Matrix<double, 3, kErrorStates> H = Eigen::Matrix<double, 3, kErrorStates>::Zero();
  H.block<3, 3>(0, ErrorStateFilter::kVel).setIdentity();
  H.block<3, 3>(0, ErrorStateFilter::kAtt) = lag * skew(f_world) * Rnow;
  H.block<3, 3>(0, ErrorStateFilter::kAccelBias) = lag * Rnow;
  const Vec3 y = v.velocity_enu_mps - h;
  UpdateOutcome o;
  if (cfg_.gps_velocity_vertical) {
    o = runUpdate<3>(y, H, Mat3::Identity() * var, gate3_);
  } else {
    o = runUpdate<2>(Eigen::Vector2d(y.head<2>()), Eigen::Matrix<double, 2, kErrorStates>(H.topRows<2>()),
                     Eigen::Matrix2d(Eigen::Matrix2d::Identity() * var), gate2_);
  }
  const InputResult r = o.numerical_failure ? InputResult::kRejectedNumerical
                        : o.accepted        ? InputResult::kAccepted
                                            : InputResult::kRejectedGate;
  record(Sensor::kGpsVelocity, r);

  // Course over ground as a heading aid (the thesis's adaptive yaw, 5.1): only fast
  // enough, and with the crab angle (wind, sideslip) as extra uncertainty.
  if (cfg_.use_gps_heading && r == InputResult::kAccepted) {
    const double speed_h = std::hypot(v.velocity_enu_mps.x(), v.velocity_enu_mps.y());
    if (speed_h < cfg_.gps_heading_min_speed_mps) {
      record(Sensor::kGpsCourse, InputResult::kRejectedLowSpeed);
    } else {
      const double course = std::atan2(v.velocity_enu_mps.y(), v.velocity_enu_mps.x());
      const double course_var = var / (speed_h * speed_h) + cfg_.crab_angle_tolerance_rad * cfg_.crab_angle_tolerance_rad;
      updateYaw(course, course_var, Sensor::kGpsCourse, &past.orientation);
    }
  }
  return r;
}

InputResult Navigator::addBaro(const BaroAltitude& b) {
  if (!std::isfinite(b.t_s) || !std::isfinite(b.altitude_msl_m) || !std::isfinite(b.variance_m2)) {
    return record(Sensor::kBaro, InputResult::kRejectedNotFinite);
  }
  if (std::fabs(b.altitude_msl_m) > 1.0e5) return record(Sensor::kBaro, InputResult::kRejectedNotFinite);
  if (!have_imu_t_ || !measurementTimeOk(b.t_s)) return record(Sensor::kBaro, InputResult::kRejectedStale);
  if (!cfg_.use_baro) return record(Sensor::kBaro, InputResult::kRejectedDisabled);
  if (phase_ != NavPhase::kRunning) return record(Sensor::kBaro, InputResult::kWaitingForInit);
  double var = b.variance_m2 > 0.0 ? b.variance_m2 : cfg_.baro_default_stddev_m * cfg_.baro_default_stddev_m;
  var = std::max(var, cfg_.baro_stddev_floor_m * cfg_.baro_stddev_floor_m);
  if (!baro_offset_known_) {
    // The baro's zero is arbitrary (MSL vs the datum's ellipsoidal height, weather):
    // its offset is a state, started from the current height estimate.
    seedBaroOffset(b.altitude_msl_m, var, b.t_s);
    baro_offset_known_ = true;
    return record(Sensor::kBaro, InputResult::kUsedForInit);
  }
  Eigen::Matrix<double, 1, kErrorStates> H = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  H(0, ErrorStateFilter::kPos + 2) = 1.0;
  H(0, ErrorStateFilter::kBaroBias) = 1.0;
  const double y = b.altitude_msl_m - (filter_.state().position_m.z() + filter_.state().baro_bias_m);
  const UpdateOutcome o = runUpdate<1>(Eigen::Matrix<double, 1, 1>(y), H, Eigen::Matrix<double, 1, 1>(var), gate1_);
  if (o.numerical_failure) return record(Sensor::kBaro, InputResult::kRejectedNumerical);
  if (o.accepted) {
    baro_consecutive_rejections_ = 0;
    return record(Sensor::kBaro, InputResult::kAccepted);
  }
  if (++baro_consecutive_rejections_ < cfg_.baro_reacquire_after_rejections ||
      cfg_.baro_reacquire_after_rejections <= 0) {
    return record(Sensor::kBaro, InputResult::kRejectedGate);
  }
  // A run of gated samples: the offset moved faster than modelled (or the baro's
  // reference stepped). Start it again from the current height instead of losing the
  // barometer for good; the height itself is not moved.
  seedBaroOffset(b.altitude_msl_m, var, b.t_s);
  baro_consecutive_rejections_ = 0;
  return record(Sensor::kBaro, InputResult::kResetBaroReacquired);
}

void Navigator::seedBaroOffset(double baro_altitude_m, double var_m2, double t_s) {
  // The offset then is baro - up, as uncertain as up plus one sample; uncorrelated with
  // the rest, so the next samples refine the offset and leave the height to the others.
  const double pz = filter_.state().position_m.z();
  filter_.seedBaroBias(baro_altitude_m - pz,
                       filter_.covariance()(ErrorStateFilter::kPos + 2, ErrorStateFilter::kPos + 2) + var_m2);
  // A new offset: its level is set again after baro_level_time_s of fixes.
  level_set_ = false;
  level_start_t_s_ = t_s;
}

InputResult Navigator::addMag(const MagSample& m) {
  if (!std::isfinite(m.t_s) || !m.field_t.allFinite() || !std::isfinite(m.variance_t2)) {
    return record(Sensor::kMag, InputResult::kRejectedNotFinite);
  }
  const Vec3 m_body = cfg_.body_from_imu * m.field_t;
  const double norm = m_body.norm();
  // Earth's field is 25-65 uT; a reading outside 1-1000 uT is a broken sensor.
  if (norm < 1e-6 || norm > 1e-3) return record(Sensor::kMag, InputResult::kRejectedDisturbed);
  if (!cfg_.use_mag) return record(Sensor::kMag, InputResult::kRejectedDisabled);
  if (have_imu_t_ && !measurementTimeOk(m.t_s)) return record(Sensor::kMag, InputResult::kRejectedStale);
  if (mag_reference_t_ > 0.0 && std::fabs(norm / mag_reference_t_ - 1.0) > cfg_.mag_field_tolerance) {
    return record(Sensor::kMag, InputResult::kRejectedDisturbed);
  }
  have_mag_ = true;
  last_mag_t_s_ = m.t_s;
  last_mag_body_t_ = m_body;
  if (phase_ != NavPhase::kRunning) return record(Sensor::kMag, InputResult::kUsedForInit);
  if (mag_reference_t_ <= 0.0) mag_reference_t_ = norm;
  if (m.t_s - last_mag_update_t_s_ < cfg_.mag_update_period_s) return record(Sensor::kMag, InputResult::kDecimated);
  last_mag_update_t_s_ = m.t_s;

  // Tilt compensation with the current attitude: the field's horizontal direction in
  // the world says where magnetic north is; it should point `declination` east of north.
  const Vec3 u = filter_.state().orientation * m_body;
  const double h = std::hypot(u.x(), u.y());
  if (h < 0.05 * norm) return record(Sensor::kMag, InputResult::kRejectedDisturbed);  // near the magnetic pole
  const double var_t2 = m.variance_t2 > 0.0 ? m.variance_t2 : cfg_.mag_default_stddev_t * cfg_.mag_default_stddev_t;
  const double var = std::max(var_t2 / (h * h), cfg_.mag_heading_stddev_floor_rad * cfg_.mag_heading_stddev_floor_rad);
  const double field_angle = std::atan2(u.y(), u.x());
  const double expected_angle = 0.5 * M_PI - cfg_.declination_rad;
  const double y = wrapAngle(expected_angle - field_angle);
  const Eigen::Matrix<double, 1, kErrorStates> H_yaw = yawJacobian(filter_.state().orientation);
  const double P_yaw = (H_yaw * filter_.covariance() * H_yaw.transpose())(0, 0);
  if (P_yaw > 0.5 * 0.5) {
    // Yaw unknown yet: take it from this reading outright (see updateYaw).
    return updateYaw(yawOf(filter_.state().orientation) + y, var, Sensor::kMag);
  }
  // Exact Jacobian of the tilt-compensated field angle: a tilt error moves the steep
  // (inclined) field's horizontal projection too, so the heading depends on roll and
  // pitch as well; ignoring that lets tilt errors leak into yaw in banked turns.
  const Eigen::RowVector3d J_world =
      (u.x() * Eigen::RowVector3d::UnitY() - u.y() * Eigen::RowVector3d::UnitX()) * (-skew(u)) / (h * h);
  Eigen::Matrix<double, 1, kErrorStates> H = Eigen::Matrix<double, 1, kErrorStates>::Zero();
  H.block<1, 3>(0, ErrorStateFilter::kAtt) = J_world * filter_.state().orientation.toRotationMatrix();
  const UpdateOutcome o = runUpdate<1>(Eigen::Matrix<double, 1, 1>(y), H, Eigen::Matrix<double, 1, 1>(var), gate1_);
  return record(Sensor::kMag, o.numerical_failure ? InputResult::kRejectedNumerical
                              : o.accepted        ? InputResult::kAccepted
                                                  : InputResult::kRejectedGate);
}

NavOutput Navigator::output(bool sync_covariance) const {
  NavOutput o;
  o.t_s = last_imu_t_s_;
  o.state = filter_.state();
  o.covariance = sync_covariance ? filter_.covariance() : filter_.propagatedCovariance();
  // The level's own uncertainty, which the filter no longer carries once it is set.
  o.covariance(ErrorStateFilter::kPos + 2, ErrorStateFilter::kPos + 2) += levelVarianceM2();
  o.angular_rate_body_rps = filter_.lastAngularRate();
  o.odom_position_m = odom_.position();
  o.odom_orientation = odom_.orientation(o.state.orientation);
  o.map_from_odom_rotation = odom_.mapFromOdomRotation();
  o.map_from_odom_translation = odom_.mapFromOdomTranslation(o.state.position_m);
  o.naive_position_m = naive_.position();
  o.naive_velocity_mps = naive_.velocity();
  o.naive_orientation = naive_.orientation();
  o.specific_force_body_mps2 = filter_.lastSpecificForce();
  o.gravity_mps2 = filter_.gravity();
  o.imu_dt_s = last_imu_dt_s_;
  return o;
}

}  // namespace navigation
}  // namespace imu_fusion
