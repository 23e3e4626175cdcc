// Accelerometer calibration (thesis 3.4.1) from still poses, gravity as the reference.
// Everything is in the input's unit (g, m/s^2 or counts); `gravity` is the local
// gravity in that unit (1 for g, 9.81 or a local value for m/s^2, g / scale for counts).
//   calibrated = matrix * (raw - offset), |calibrated| = gravity at rest.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "imu_fusion/calibration/ellipsoid_fit.h"
#include "imu_fusion/calibration/still_detection.h"

namespace imu_fusion {
namespace calibration {

struct AccelPose {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // averaged still reading
  std::size_t samples = 0;
};

std::vector<AccelPose> posesFromSegments(const std::vector<StillSegment>& segments);

struct AccelCalibration {
  bool ok = false;
  std::string error;
  std::string method;                               // "six_position" or "ellipsoid"
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d gain = Eigen::Vector3d::Ones();   // diagonal of matrix for six_position / axis-aligned
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  bool full_matrix = false;                         // matrix has cross-axis terms
  double magnitude_spread_pct = 0.0;                // 100 std/mean |calibrated| over the poses
  double raw_magnitude_spread_pct = 0.0;            // 100 std/mean |raw| over the poses
  double max_gravity_error_pct = 0.0;               // max | |calibrated| - gravity | / gravity
  std::size_t poses = 0;
};

// Thesis 3.35/3.36 on each axis: offset = (mean(+g) + mean(-g)) / 2,
// gain = gravity / ((mean(+g) - mean(-g)) / 2). A pose counts for the axis whose reading
// dominates it (|component| >= min_alignment |reading|, i.e. within ~25 deg of the axis
// by default); several poses of the same side are averaged by sample count. All six sides
// are needed, a missing one is an error naming it.
AccelCalibration calibrateAccelSixPosition(const std::vector<AccelPose>& poses, double gravity,
                                           double min_alignment = 0.9);

// Ellipsoid fit of arbitrary still poses (at least 9 for the general model, 6 for the
// axis-aligned one, spanning enough orientations), scaled to |calibrated| = gravity.
AccelCalibration calibrateAccelEllipsoid(const std::vector<AccelPose>& poses, double gravity,
                                         EllipsoidModel model = EllipsoidModel::kGeneral);

}  // namespace calibration
}  // namespace imu_fusion
