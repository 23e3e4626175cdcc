#include "imu_fusion/aided_attitude.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace imu_fusion {

namespace {

// |q| this close to 1 counts as a unit quaternion (a message's rounding), then normalised.
constexpr double kUnitTolerance = 1e-3;

// The same rotation with w >= 0, so that interpolations take the short way.
Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) {
  return q.w() < 0 ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// Rotation vector of a unit quaternion (axis * angle), angle in [0, pi].
Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = canonical(q_in);
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

bool validCovariance(const Eigen::Matrix3d& P) {
  if (!P.allFinite()) return false;
  for (int i = 0; i < 3; ++i) {
    if (P(i, i) < 0) return false;
    for (int j = 0; j < i; ++j)
      if (std::fabs(P(i, j) - P(j, i)) > 1e-9 * std::max(1.0, std::fabs(P(i, j)))) return false;
  }
  return true;
}

}  // namespace

AidedAttitude::AidedAttitude(const AidedAttitudeParams& params) : params_(params) {}

void AidedAttitude::reset() {
  target_ = Source::kAhrs;
  c_target_ = c_from_ = Quat::Identity();
  switched_ = false;
  have_offer_ = false;
  covariance_aid_.setZero();
}

AidedAttitude::Quat AidedAttitude::correctionAt(double t_s) const {
  if (!switched_ || !(params_.blend_s > 0)) return c_target_;
  const double s = (t_s - t_switch_s_) / params_.blend_s;
  if (s >= 1.0) return c_target_;
  return c_from_.slerp(std::max(0.0, s), c_target_).normalized();
}

void AidedAttitude::switchTo(Source target, double t_s) {
  // The blend starts where the output is now, so the output does not jump.
  c_from_ = canonical(correctionAt(t_s));
  t_switch_s_ = t_s;
  switched_ = true;
  target_ = target;
  if (target == Source::kAided) ++switches_to_aided_;
  else ++switches_to_ahrs_;
}

AidedAttitude::OfferResult AidedAttitude::offer(double t_s, const Quat& q_aid_in, const Mat3& covariance_aid,
                                                const Quat& q_ahrs_at_t) {
  const double n_aid = q_aid_in.norm(), n_ahrs = q_ahrs_at_t.norm();
  if (!std::isfinite(t_s) || !std::isfinite(n_aid) || !std::isfinite(n_ahrs) ||
      std::fabs(n_aid - 1.0) > kUnitTolerance || std::fabs(n_ahrs - 1.0) > kUnitTolerance ||
      !validCovariance(covariance_aid)) {
    return OfferResult::kRejectedInvalid;
  }
  if (have_offer_ && t_s < last_offer_t_s_) return OfferResult::kRejectedOutOfOrder;
  // World-frame correction that turns the AHRS's orientation into the offered one.
  const Quat c = canonical((q_aid_in.normalized() * q_ahrs_at_t.normalized().conjugate()).normalized());
  if (target_ != Source::kAided) switchTo(Source::kAided, t_s);
  c_target_ = c;
  covariance_aid_ = 0.5 * (covariance_aid + covariance_aid.transpose());
  have_offer_ = true;
  last_offer_t_s_ = t_s;
  return OfferResult::kAccepted;
}

AidedAttitude::Output AidedAttitude::output(double t_s, const Quat& q_ahrs, const Mat3& covariance_ahrs) {
  Output out;
  // No offer for timeout_s: the aided attitude is over, back to the AHRS alone.
  if (target_ == Source::kAided && t_s - last_offer_t_s_ > params_.timeout_s) {
    switchTo(Source::kAhrs, t_s);
    c_target_ = Quat::Identity();
    out.switched_to_ahrs = true;
  }
  const Quat c = correctionAt(t_s);
  out.orientation = (c * q_ahrs).normalized();
  out.source = target_;
  // What is left of the blend: the output is the followed source turned by r.
  const Vec3 r = rotationVector(c * c_target_.conjugate());
  out.blending = switched_ && params_.blend_s > 0 && t_s - t_switch_s_ < params_.blend_s;
  const Mat3& P_source = target_ == Source::kAided ? covariance_aid_ : covariance_ahrs;
  out.covariance = P_source + r * r.transpose();
  out.correction_rad = rotationVector(c).norm();
  return out;
}

bool attitudeOffered(const AttitudeOfferGate& gate, double t_s, double last_gps_t_s,
                     const Eigen::Matrix3d& attitude_covariance_world) {
  if (last_gps_t_s < 0 || !(t_s - last_gps_t_s <= gate.max_gps_age_s)) return false;
  if (!attitude_covariance_world.allFinite()) return false;
  const double max_var = gate.max_stddev_rad * gate.max_stddev_rad;
  // The largest variance over all axes (not only the world's x, y, z).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(attitude_covariance_world, Eigen::EigenvaluesOnly);
  return eig.eigenvalues().maxCoeff() <= max_var;
}

}  // namespace imu_fusion
