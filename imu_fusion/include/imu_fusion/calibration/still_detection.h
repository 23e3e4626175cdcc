// Still-period detection for calibration recordings: a sample is still when the
// per-axis standard deviation of the signal in a window centred on it stays below a
// threshold; runs of still samples lasting at least min_duration_s are still segments
// (still poses of the accelerometer, the gyroscope's rest periods).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace imu_fusion {
namespace calibration {

struct StillDetectionOptions {
  double window_s = 0.5;            // centred window of the moving standard deviation
  double max_std = 0.0;             // per-axis std threshold, input unit; 0 = relative below
  double max_relative_std = 0.01;   // threshold as a fraction of the median |v| (accelerometer)
  double min_duration_s = 1.0;      // shortest still segment kept
};

struct StillSegment {
  std::size_t begin = 0, end = 0;   // sample range [begin, end)
  double t_begin_s = 0.0, t_end_s = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d std = Eigen::Vector3d::Zero();
  std::size_t count() const { return end - begin; }
};

// t_s must be non-decreasing and as long as v; otherwise no segment.
std::vector<bool> stillMask(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& v,
                            double max_std, double window_s);
std::vector<StillSegment> findStillSegments(const std::vector<double>& t_s,
                                            const std::vector<Eigen::Vector3d>& v,
                                            const StillDetectionOptions& options = StillDetectionOptions());

}  // namespace calibration
}  // namespace imu_fusion
