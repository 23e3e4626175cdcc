// Gyroscope offset at rest and gain from a known rotation.
#include "imu_fusion/calibration/gyroscope_calibration.h"

#include <cmath>
#include <sstream>

namespace imu_fusion {
namespace calibration {

GyroOffset estimateGyroOffset(const std::vector<Eigen::Vector3d>& rates, double max_std,
                              std::size_t min_samples) {
  GyroOffset o;
  if (rates.size() < min_samples) {
    o.error = "too few still gyro samples: " + std::to_string(rates.size()) + " < " + std::to_string(min_samples);
    return o;
  }
  for (const auto& r : rates) {
    if (!r.allFinite()) {
      o.error = "a gyro sample is not finite";
      return o;
    }
    o.offset += r;
  }
  o.offset /= static_cast<double>(rates.size());
  for (const auto& r : rates) o.std += (r - o.offset).cwiseAbs2();
  o.std = (o.std / static_cast<double>(rates.size())).cwiseSqrt();
  o.samples = rates.size();
  if (max_std > 0 && o.std.maxCoeff() > max_std) {
    std::ostringstream s;
    s << "the board was not still: gyro std " << o.std.maxCoeff() << " > " << max_std
      << " (record again without touching the board)";
    o.error = s.str();
    return o;
  }
  o.ok = true;
  return o;
}

GyroOffset gyroOffsetFromStillSegments(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& rates,
                                       const StillDetectionOptions& options, double max_rate) {
  GyroOffset o;
  if (!(options.max_std > 0)) {
    o.error = "gyro still detection needs an absolute max_std";
    return o;
  }
  std::vector<Eigen::Vector3d> still;
  for (const auto& seg : findStillSegments(t_s, rates, options)) {
    if (max_rate > 0 && seg.mean.norm() > max_rate) continue;
    for (std::size_t i = seg.begin; i < seg.end; ++i) still.push_back(rates[i]);
  }
  if (still.empty()) {
    o.error = "no still period found (keep the board still for a few seconds before and after the rotation)";
    return o;
  }
  return estimateGyroOffset(still, 0.0, 1);
}

GyroGain estimateGyroGain(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& rates,
                          const Eigen::Vector3d& offset, int axis, double known_angle,
                          double max_relative_error) {
  GyroGain g;
  g.axis = axis;
  g.known_angle = known_angle;
  if (axis < 0 || axis > 2) {
    g.error = "axis must be x, y or z";
    return g;
  }
  if (!(std::fabs(known_angle) > 0) || !std::isfinite(known_angle)) {
    g.error = "the known rotation angle must be non-zero";
    return g;
  }
  if (t_s.size() != rates.size() || rates.size() < 10) {
    g.error = "too few gyro samples for a rotation: " + std::to_string(rates.size());
    return g;
  }
  for (std::size_t i = 1; i < rates.size(); ++i) {
    if (!(t_s[i] >= t_s[i - 1]) || !rates[i].allFinite()) {
      g.error = "time goes backwards or a sample is not finite at sample " + std::to_string(i);
      return g;
    }
    g.integrated += 0.5 * (t_s[i] - t_s[i - 1]) * ((rates[i] - offset) + (rates[i - 1] - offset));
  }
  const double turned = g.integrated(axis);
  const double relative = std::fabs(std::fabs(turned) - std::fabs(known_angle)) / std::fabs(known_angle);
  if (!(relative <= max_relative_error)) {
    std::ostringstream s;
    s << "integrated " << turned << " about axis " << "xyz"[axis] << " for a rotation of " << known_angle
      << ": more than " << 100 * max_relative_error << " % off (wrong axis, angle or unit?)";
    g.error = s.str();
    return g;
  }
  g.gain = std::fabs(known_angle) / std::fabs(turned);
  g.reversed = (turned > 0) != (known_angle > 0);
  g.ok = true;
  return g;
}

}  // namespace calibration
}  // namespace imu_fusion
