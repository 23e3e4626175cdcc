// The navigation filter moved from outside: set pose, set datum, and the checks that
// decide whether a request is acceptable.
#include "imu_fusion/navigation/navigator.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace imu_fusion {
namespace navigation {

namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

}  // namespace

std::string checkCovariance(const Mat6& c) {
  if (!c.allFinite()) return "covariance not finite";
  const double scale = std::max(1.0, c.cwiseAbs().maxCoeff());
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return "covariance not symmetric";
  // Positive semidefinite: no eigenvalue below zero (beyond rounding).
  const double min_eig = Eigen::SelfAdjointEigenSolver<Mat6>(c, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (min_eig < -1e-9 * scale) return format("covariance not positive semidefinite (eigenvalue %.3g)", min_eig);
  return "";
}

std::string checkPose(const PoseRequest& r) {
  if (!r.position_m.allFinite()) return "position not finite";
  if (r.position_m.norm() > kMaxPoseDistanceM) {
    return format("position %.0f m from the datum, beyond %.0f m", r.position_m.norm(), kMaxPoseDistanceM);
  }
  if (!r.orientation.coeffs().allFinite()) return "orientation not finite";
  if (std::fabs(r.orientation.norm() - 1.0) > 0.01) {
    return format("orientation not a unit quaternion (norm %.4f)", r.orientation.norm());
  }
  return checkCovariance(r.covariance);
}

std::string checkDatum(double lat, double lon, double h) {
  if (!std::isfinite(lat) || !std::isfinite(lon) || !std::isfinite(h)) return "latitude, longitude or altitude not finite";
  if (std::fabs(lat) > 90.0) return format("latitude %.6f deg outside -90..90", lat);
  if (lon < -180.0 || lon > 360.0) return format("longitude %.6f deg outside -180..360", lon);
  if (std::fabs(h) > 1.0e5) return format("altitude %.1f m outside +-100 km of the ellipsoid", h);
  return "";
}

ControlResult Navigator::setPose(const PoseRequest& r) {
  ControlResult out;
  out.message = checkPose(r);
  if (!out.message.empty()) return out;
  if (!running()) {
    out.message = std::string("filter not running yet (") + toString(phase_) + "): the first fix sets the pose";
    return out;
  }
  NominalState x = filter_.state();
  ErrorCovariance P = filter_.covariance();
  x.position_m = r.position_m;
  x.orientation = r.orientation.normalized();
  if (!r.keep_velocity) x.velocity_mps.setZero();

  // The request's attitude error is about the map axes, the filter's about the body's:
  // dtheta_body = R' dtheta_map, so the attitude rows and columns turn with R'.
  Mat6 T = Mat6::Identity();
  T.block<3, 3>(3, 3) = x.orientation.toRotationMatrix().transpose();
  Mat6 C = T * r.covariance * T.transpose();
  for (int i = 0; i < 3; ++i) {
    C(i, i) = std::max(C(i, i), kPosePositionVarianceFloorM2);
    C(i + 3, i + 3) = std::max(C(i + 3, i + 3), kPoseAttitudeVarianceFloorRad2);
  }
  // The new pose is uncorrelated with the rest of the state (its biases are kept).
  constexpr int kP = ErrorStateFilter::kPos, kV = ErrorStateFilter::kVel, kA = ErrorStateFilter::kAtt;
  P.middleRows<3>(kP).setZero();
  P.middleCols<3>(kP).setZero();
  P.middleRows<3>(kA).setZero();
  P.middleCols<3>(kA).setZero();
  P.block<3, 3>(kP, kP) = C.block<3, 3>(0, 0);
  P.block<3, 3>(kP, kA) = C.block<3, 3>(0, 3);
  P.block<3, 3>(kA, kP) = C.block<3, 3>(3, 0);
  P.block<3, 3>(kA, kA) = C.block<3, 3>(3, 3);
  if (!r.keep_velocity) {
    // Set at rest: as sure of the zero as an initialisation at rest.
    P.middleRows<3>(kV).setZero();
    P.middleCols<3>(kV).setZero();
    P.block<3, 3>(kV, kV) = Mat3::Identity() * cfg_.init_velocity_stddev_mps * cfg_.init_velocity_stddev_mps;
  }
  filter_.initialise(x, P);
  // The trajectory before the jump is no reference for delayed measurements.
  history_.clear();
  odom_.reset(x.position_m);
  naive_.reset(x.position_m, x.velocity_mps);
  gps_consecutive_rejections_ = 0;
  baro_offset_known_ = false;  // the height moved: the baro offset starts again
  out.ok = true;
  out.message = format("pose set at %.2f, %.2f, %.2f m", x.position_m.x(), x.position_m.y(), x.position_m.z());
  return out;
}

ControlResult Navigator::setDatum(double lat, double lon, double h) {
  ControlResult out;
  out.message = checkDatum(lat, lon, h);
  if (!out.message.empty()) return out;
  const LocalDatum old = datum_;
  datum_.set(lat, lon, h);
  // Kept by reset(), as a configured datum is.
  cfg_.datum_fixed = true;
  cfg_.datum_latitude_deg = lat;
  cfg_.datum_longitude_deg = lon;
  cfg_.datum_altitude_m = h;
  if (cfg_.gravity_from_latitude) filter_.setGravity(datum_.normalGravityMps2());
  out.ok = true;
  out.message = format("datum %.7f, %.7f, %.2f m", lat, lon, h);
  if (!running() || !old.isSet()) return out;

  // Re-express the state: the position through geodetic coordinates, every vector
  // turned from the old ENU axes into the new ones (they differ by the meridians'
  // convergence and the curvature between the two origins).
  const Mat3 Rn = datum_.rotationFrom(old);
  const Quat qn(Rn);
  const auto reexpress = [&](const Vec3& p_old) {
    double la = 0.0, lo = 0.0, al = 0.0;
    old.toGeodetic(p_old, &la, &lo, &al);
    return datum_.toEnu(la, lo, al);
  };
  NominalState x = filter_.state();
  const Vec3 p_old = x.position_m;
  x.position_m = reexpress(p_old);
  x.velocity_mps = Rn * x.velocity_mps;
  odom_.noteYawBeforeUpdate(x.orientation);
  x.orientation = (qn * x.orientation).normalized();
  odom_.noteYawAfterUpdate(x.orientation);  // odom stays continuous; map -> odom turns
  x.gps_bias_m = Rn * x.gps_bias_m;
  // Baro offset = baro altitude - map up: the same baro reading, another up.
  x.baro_bias_m += p_old.z() - x.position_m.z();
  // Covariance: position, velocity and GPS error are map vectors, the attitude error is
  // about the body axes (unchanged).
  ErrorStateFilter::Block blocks[] = {ErrorStateFilter::kPos, ErrorStateFilter::kVel, ErrorStateFilter::kGpsBias};
  ErrorCovariance T = ErrorCovariance::Identity();
  for (const ErrorStateFilter::Block b : blocks) T.block<3, 3>(b, b) = Rn;
  const ErrorCovariance P = T * filter_.covariance() * T.transpose();
  filter_.initialise(x, P);
  history_.clear();
  if (naive_.started()) naive_.reset(reexpress(naive_.position()), Rn * naive_.velocity());
  out.message += format("; state now at %.2f, %.2f, %.2f m", x.position_m.x(), x.position_m.y(), x.position_m.z());
  return out;
}

}  // namespace navigation
}  // namespace imu_fusion
