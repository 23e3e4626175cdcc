// Six-position and ellipsoid accelerometer calibration from still poses.
#include "imu_fusion/calibration/accelerometer_calibration.h"

#include <algorithm>
#include <cmath>

namespace imu_fusion {
namespace calibration {
namespace {

void fillResiduals(const std::vector<AccelPose>& poses, double gravity, AccelCalibration& c) {
  std::vector<Eigen::Vector3d> means;
  for (const auto& p : poses) means.push_back(p.mean);
  c.magnitude_spread_pct = magnitudeSpreadPct(means, c.offset, c.matrix);
  c.raw_magnitude_spread_pct = magnitudeSpreadPct(means, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  c.max_gravity_error_pct = 0.0;
  for (const auto& m : means)
    c.max_gravity_error_pct = std::max(
        c.max_gravity_error_pct, 100.0 * std::fabs((c.matrix * (m - c.offset)).norm() - gravity) / gravity);
  c.poses = poses.size();
}

}  // namespace

std::vector<AccelPose> posesFromSegments(const std::vector<StillSegment>& segments) {
  std::vector<AccelPose> poses;
  for (const auto& s : segments) poses.push_back(AccelPose{s.mean, s.count()});
  return poses;
}

AccelCalibration calibrateAccelSixPosition(const std::vector<AccelPose>& poses, double gravity,
                                           double min_alignment) {
  AccelCalibration c;
  c.method = "six_position";
  if (!(gravity > 0) || !std::isfinite(gravity)) {
    c.error = "gravity must be positive";
    return c;
  }
  if (poses.size() < 6) {
    c.error = "too few still poses for the six-position method: " + std::to_string(poses.size()) +
              " < 6 (one with each axis up and one with it down)";
    return c;
  }
  Eigen::Matrix<double, 3, 2> sum = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Matrix<double, 3, 2> weight = Eigen::Matrix<double, 3, 2>::Zero();
  for (const auto& p : poses) {
    if (!p.mean.allFinite() || p.samples == 0) continue;
    Eigen::Index axis;
    const double dominant = p.mean.cwiseAbs().maxCoeff(&axis);
    if (dominant < min_alignment * p.mean.norm()) continue;  // tilted pose: no use here
    const int side = p.mean(axis) > 0 ? 0 : 1;
    const double w = static_cast<double>(p.samples);
    sum(axis, side) += w * p.mean(axis);
    weight(axis, side) += w;
  }
  std::string missing;
  const char* names[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      if (weight(axis, side) == 0) missing += std::string(missing.empty() ? "" : ", ") + (side ? "-" : "+") + names[axis];
  if (!missing.empty()) {
    c.error = "six-position calibration lacks a still pose with " + missing +
              " along gravity (each axis must point up and down once)";
    return c;
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double plus = sum(axis, 0) / weight(axis, 0), minus = sum(axis, 1) / weight(axis, 1);
    c.offset(axis) = 0.5 * (plus + minus);
    c.gain(axis) = gravity / (0.5 * (plus - minus));
  }
  c.matrix = c.gain.asDiagonal();
  fillResiduals(poses, gravity, c);
  c.ok = true;
  return c;
}

AccelCalibration calibrateAccelEllipsoid(const std::vector<AccelPose>& poses, double gravity,
                                         EllipsoidModel model) {
  AccelCalibration c;
  c.method = "ellipsoid";
  if (!(gravity > 0) || !std::isfinite(gravity)) {
    c.error = "gravity must be positive";
    return c;
  }
  std::vector<Eigen::Vector3d> means;
  for (const auto& p : poses) means.push_back(p.mean);
  EllipsoidFitOptions o;
  o.model = model;
  o.min_points = model == EllipsoidModel::kGeneral ? 9 : 6;
  o.target_radius = gravity;
  o.time_series = false;
  o.min_relative_spread = 0.2;   // poses must differ by a good fraction of g
  o.outlier_sigma = 0.0;         // few points: every pose counts
  const EllipsoidFit fit = fitEllipsoid(means, o);
  if (!fit.ok) {
    c.error = "accelerometer ellipsoid fit on " + std::to_string(poses.size()) + " still poses: " + fit.error;
    return c;
  }
  c.offset = fit.offset;
  c.matrix = fit.matrix;
  c.gain = fit.matrix.diagonal();
  c.full_matrix = model == EllipsoidModel::kGeneral;
  fillResiduals(poses, gravity, c);
  c.ok = true;
  return c;
}

}  // namespace calibration
}  // namespace imu_fusion
