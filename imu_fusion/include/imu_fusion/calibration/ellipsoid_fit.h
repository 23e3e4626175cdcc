// Ellipsoid fit of 3-axis readings that should all have the same magnitude: the
// magnetometer's hard/soft iron (thesis 3.4.3) and the accelerometer's offset, gain and
// misalignment from still poses.
//
// Model: a reading x is a distorted true vector v of constant length,
//   x = D v + offset   (D any invertible 3x3),
// so the readings lie on the ellipsoid (x - offset)^T A (x - offset) = 1. The fit is an
// algebraic least-squares quadric fit, done on data centred on its mean and scaled to
// unit RMS radius (the mean of points on an ellipsoid lies inside it, so the quadric's
// constant term can be fixed to 1 without losing generality, and the normal equations
// stay well conditioned whatever the unit). The result is the symmetric positive
// definite matrix  matrix = c * sqrtm(A)  and the offset, with
//   calibrated = matrix * (x - offset)
// on a sphere. A symmetric matrix is all a magnitude-only fit can tell: a rotation of
// the calibrated frame leaves every magnitude unchanged.
//
// Scale c: target_radius > 0 puts the calibrated vectors on that radius (gravity for the
// accelerometer); target_radius == 0 keeps the mean magnitude of (x - offset), so the
// calibrated values stay in the input's unit and size (magnetometer).
//
// Degenerate data gives ok == false with a message, never a fit:
//   - fewer than min_points points;
//   - the sensor barely moved: the largest principal standard deviation of the points
//     is below min_relative_spread times their RMS magnitude;
//   - the points do not span enough orientations: the smallest principal standard
//     deviation is below min_spread_ratio times the largest (a rotation about one axis
//     only puts the points on a plane), or, for a smooth time series, below
//     min_motion_snr/2 times the noise (estimated from successive differences, and used
//     only when it is below largest spread / min_motion_snr, i.e. a real noise figure);
//   - an ill-conditioned design matrix (condition number above max_condition);
//   - an offset the data do not pin down: its linearised standard deviation (parameter
//     covariance sigma^2 (D'D)^-1 carried to the centre) above max_offset_uncertainty
//     times the radius (points on a cap of orientations fit many ellipsoids);
//   - the quadric is not an ellipsoid (matrix not positive definite);
//   - the fit does not describe the data: the calibrated magnitude still spreads more
//     than max_residual_spread_pct (a still board with a noisy sensor looks like a
//     cloud, not a shell: the checks above cannot tell it from points in random order).
// Outliers: after the first fit, points whose radial residual is more than
// outlier_sigma robust standard deviations (1.4826 MAD) from the median are dropped and
// the fit is done again on the rest, all points judged anew each time, until the inlier
// set no longer changes (at most 3 refits).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace imu_fusion {
namespace calibration {

enum class EllipsoidModel {
  kGeneral,      // offset + symmetric 3x3 (9 parameters): scale, cross-coupling
  kAxisAligned,  // offset + per-axis gain (6 parameters)
};

struct EllipsoidFitOptions {
  EllipsoidModel model = EllipsoidModel::kGeneral;
  std::size_t min_points = 12;
  double target_radius = 0.0;        // 0: keep the mean magnitude of (x - offset)
  bool time_series = true;           // points are successive samples: estimate noise
  double noise_std = 0.0;            // per-axis noise, input unit; 0 = estimate (time series)
  double min_spread_ratio = 0.1;     // smallest / largest principal standard deviation
  double min_motion_snr = 10.0;      // see the planar check above
  double min_relative_spread = 0.02; // largest principal std / RMS |x|
  double max_condition = 1e5;        // of the normalised design matrix (sqrt of eigen ratio)
  double outlier_sigma = 4.0;        // <= 0: no outlier rejection
  double max_residual_spread_pct = 5.0;  // refuse a fit whose calibrated |x| spreads more
  double max_offset_uncertainty = 0.005; // refuse when the offset std exceeds this x radius (error ~2x std)
};

struct EllipsoidFit {
  bool ok = false;
  std::string error;                             // why not, when !ok
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();
  double radius = 0.0;                           // mean |matrix (x - offset)|, input unit
  double magnitude_spread_pct = 0.0;             // 100 std/mean of |calibrated|, inliers
  double raw_magnitude_spread_pct = 0.0;         // 100 std/mean of |x|, all points
  std::size_t points_used = 0;
  std::size_t outliers_dropped = 0;
  double spread_ratio = 0.0;                     // smallest / largest principal std
  double motion_snr = 0.0;                       // largest principal std / noise std
  double condition = 0.0;                        // of the normalised design matrix
  double offset_uncertainty = 0.0;               // linearised offset std / radius (0 if not estimable)
};

EllipsoidFit fitEllipsoid(const std::vector<Eigen::Vector3d>& points,
                          const EllipsoidFitOptions& options = EllipsoidFitOptions());

// 100 * std / mean of |matrix (x - offset)| over points (0 for no points).
double magnitudeSpreadPct(const std::vector<Eigen::Vector3d>& points,
                          const Eigen::Vector3d& offset, const Eigen::Matrix3d& matrix);

// Robust per-axis noise standard deviation of a time series from the successive
// differences: 1.4826 MAD(diff) / sqrt(2), RMS over the axes. 0 with fewer than 3 points.
double estimateNoiseStd(const std::vector<Eigen::Vector3d>& points);

}  // namespace calibration
}  // namespace imu_fusion
