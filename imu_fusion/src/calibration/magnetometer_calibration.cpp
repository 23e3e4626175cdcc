// Hard-iron min/max fit and heading sweep analysis.
#include "imu_fusion/calibration/magnetometer_calibration.h"

#include <algorithm>
#include <cmath>

namespace imu_fusion {
namespace calibration {

EllipsoidFitOptions magnetometerFitOptions() {
  EllipsoidFitOptions o;
  o.model = EllipsoidModel::kGeneral;
  o.min_points = 50;
  o.target_radius = 0.0;
  o.time_series = true;
  return o;
}

EllipsoidFit fitHardIronMinMax(const std::vector<Eigen::Vector3d>& points, std::size_t min_points,
                               double min_motion_snr) {
  EllipsoidFit fit;
  if (points.size() < std::max<std::size_t>(min_points, 2)) {
    fit.error = "too few points for a min/max fit: " + std::to_string(points.size()) + " < " +
                std::to_string(std::max<std::size_t>(min_points, 2));
    return fit;
  }
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    if (!p.allFinite()) {
      fit.error = "a point is not finite (NaN or inf)";
      return fit;
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double noise = estimateNoiseStd(points);
  const Eigen::Vector3d half = 0.5 * (hi - lo);
  double rms = 0;
  for (const auto& p : points) rms += p.squaredNorm();
  rms = std::sqrt(rms / static_cast<double>(points.size()));
  // Every axis must swing by a similar amount (it pointed along and against the field),
  // far above the noise and by a good part of the magnitude.
  if (!(half.minCoeff() > 0) || half.minCoeff() < 0.3 * half.maxCoeff() ||
      half.maxCoeff() < 0.05 * rms ||
      (noise > 0 && 2.0 * half.maxCoeff() > min_motion_snr * noise && 2.0 * half.minCoeff() < min_motion_snr * noise)) {
    fit.error = "an axis barely changed (half-ranges " + std::to_string(half(0)) + ", " + std::to_string(half(1)) +
                ", " + std::to_string(half(2)) + ", noise " + std::to_string(noise) +
                "): turn the sensor so that every axis points both along and against the field";
    return fit;
  }
  fit.offset = 0.5 * (hi + lo);
  const double mean_half = half.mean();
  fit.matrix = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) fit.matrix(i, i) = mean_half / half(i);
  // Keep the mean magnitude of (x - offset).
  double raw_r = 0, cal_r = 0;
  for (const auto& p : points) {
    raw_r += (p - fit.offset).norm();
    cal_r += (fit.matrix * (p - fit.offset)).norm();
  }
  fit.matrix *= raw_r / cal_r;
  fit.radius = raw_r / static_cast<double>(points.size());
  fit.points_used = points.size();
  fit.magnitude_spread_pct = magnitudeSpreadPct(points, fit.offset, fit.matrix);
  fit.raw_magnitude_spread_pct = magnitudeSpreadPct(points, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  fit.motion_snr = noise > 0 ? 2.0 * half.minCoeff() / noise : INFINITY;
  if (fit.magnitude_spread_pct > 10.0) {
    fit.error = "the min/max calibration leaves a magnitude spread of " + std::to_string(fit.magnitude_spread_pct) +
                " % (at most 10 %): the readings are not a sphere around the offset (a still noisy board, "
                "spikes, or strong soft iron: use the ellipsoid fit)";
    return fit;
  }
  fit.ok = true;
  return fit;
}

double horizontalFieldAngleRad(const Eigen::Vector3d& field) { return std::atan2(field.y(), field.x()); }

AngleSweep analyzeAngleSweep(const std::vector<double>& angles_rad) {
  AngleSweep s;
  if (angles_rad.empty()) return s;
  s.unwrapped_rad.reserve(angles_rad.size());
  double offset = 0.0;
  s.unwrapped_rad.push_back(angles_rad.front());
  for (std::size_t i = 1; i < angles_rad.size(); ++i) {
    const double step = angles_rad[i] - angles_rad[i - 1];
    if (step > M_PI) offset -= 2 * M_PI;
    if (step < -M_PI) offset += 2 * M_PI;
    s.unwrapped_rad.push_back(angles_rad[i] + offset);
  }
  s.net_sweep_rad = s.unwrapped_rad.back() - s.unwrapped_rad.front();
  const double dir = s.net_sweep_rad >= 0 ? 1.0 : -1.0;
  double extreme = dir * s.unwrapped_rad.front();
  for (double a : s.unwrapped_rad) {
    extreme = std::max(extreme, dir * a);
    s.max_reversal_rad = std::max(s.max_reversal_rad, extreme - dir * a);
  }
  return s;
}

bool AngleSweep::coversMonotonically(double min_sweep_rad, double max_reversal_allowed_rad) const {
  return std::fabs(net_sweep_rad) >= min_sweep_rad && max_reversal_rad <= max_reversal_allowed_rad;
}

}  // namespace calibration
}  // namespace imu_fusion
