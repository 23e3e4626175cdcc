// Requests that move the navigation filter from outside (the node's ~set_pose and
// ~set_datum services): what they carry, what makes them acceptable, and the answer.
// Each check names what is wrong, so that a refusal can say why.
#pragma once

#include "imu_fusion/navigation/nav_types.h"

#include <string>

namespace imu_fusion {
namespace navigation {

using Mat6 = Eigen::Matrix<double, 6, 6>;

/// A pose in the map frame (ENU around the datum) with its covariance: position (m^2)
/// and rotation about the map axes (rad^2), as geometry_msgs/PoseWithCovariance.
struct PoseRequest {
  Vec3 position_m = Vec3::Zero();
  Quat orientation = Quat::Identity();  ///< map <- body
  Mat6 covariance = Mat6::Identity();
  bool keep_velocity = false;           ///< false: the velocity becomes zero
};

struct ControlResult {
  bool ok = false;
  std::string message;  ///< why it was refused, or what was done
};

/// Farthest a set pose may lie from the datum (m): the map frame is a local one.
constexpr double kMaxPoseDistanceM = 1.0e5;
/// Floors on a set pose's variances (m^2, rad^2): a zero (robot_localization's users
/// often send one) would make the filter certain and gate every later fix.
constexpr double kPosePositionVarianceFloorM2 = 1.0e-4;
constexpr double kPoseAttitudeVarianceFloorRad2 = 1.0e-6;

/// Empty when the pose is acceptable, else the reason.
std::string checkPose(const PoseRequest& r);
/// Empty when the 6x6 matrix is a covariance (finite, symmetric, positive semidefinite).
std::string checkCovariance(const Mat6& c);
/// Empty when (lat, lon, h) is a usable datum (finite, on the earth, |h| <= 1e5 m).
std::string checkDatum(double latitude_deg, double longitude_deg, double altitude_m);

}  // namespace navigation
}  // namespace imu_fusion
