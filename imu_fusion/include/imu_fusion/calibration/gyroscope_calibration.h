// Gyroscope calibration (thesis 3.4.2): the offset is the mean rate while still; the
// gain of one axis is known_angle / integral of (rate - offset) dt over a rotation by a
// known angle (180 or 360 deg) about that axis (3.38), so that
//   calibrated = gain .* (raw - offset).
// Units: any rate unit (deg/s, rad/s, counts); the angle in the same unit times seconds.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "imu_fusion/calibration/still_detection.h"

namespace imu_fusion {
namespace calibration {

struct GyroOffset {
  bool ok = false;
  std::string error;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d std = Eigen::Vector3d::Zero();  // per-axis std of the still samples
  std::size_t samples = 0;
};

// Offset from a recording that must be still throughout: error when fewer than
// min_samples samples or when an axis' standard deviation exceeds max_std (the board
// moved: record again, or use gyroOffsetFromStillSegments).
GyroOffset estimateGyroOffset(const std::vector<Eigen::Vector3d>& rates, double max_std,
                              std::size_t min_samples = 50);

// Offset from the still segments (std below options.max_std, which must be set) of a
// recording with motion in it, e.g. before and after the rotation; segments whose mean
// rate exceeds max_rate (a steady turn) are not rest. Error when none is found.
GyroOffset gyroOffsetFromStillSegments(const std::vector<double>& t_s,
                                       const std::vector<Eigen::Vector3d>& rates,
                                       const StillDetectionOptions& options, double max_rate);

struct GyroGain {
  bool ok = false;
  std::string error;
  int axis = 2;
  double known_angle = 0.0;
  Eigen::Vector3d integrated = Eigen::Vector3d::Zero();  // integral of (rate - offset), all axes
  double gain = 1.0;               // known_angle / |integrated(axis)|
  bool reversed = false;           // the axis integrated against the sign of known_angle
};

// Trapezoidal integral over the whole recording. Errors: non-monotonic time, fewer than
// 10 samples, or an integral more than max_relative_error away from |known_angle| (wrong
// axis, angle or unit; the gain is meant to be a small correction).
GyroGain estimateGyroGain(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& rates,
                          const Eigen::Vector3d& offset, int axis, double known_angle,
                          double max_relative_error = 0.3);

}  // namespace calibration
}  // namespace imu_fusion
