// Algebraic ellipsoid fit with coverage checks and one outlier-rejecting refit.
#include "imu_fusion/calibration/ellipsoid_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace imu_fusion {
namespace calibration {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

// Symmetric square root of a symmetric positive definite matrix.
Eigen::Matrix3d sqrtSpd(const Eigen::Matrix3d& a) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a);
  return es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() *
         es.eigenvectors().transpose();
}

struct RawFit {
  bool ok = false;
  std::string error;
  Eigen::Vector3d centre;   // normalised coordinates
  Eigen::Matrix3d to_unit;  // maps (y - centre) onto the unit sphere
  double condition = 0.0;
  double centre_std = 0.0;  // linearised standard deviation of |centre|, normalised units
};

// Quadric parameters -> (A, b).
void unpack(const Eigen::VectorXd& p, EllipsoidModel model, Eigen::Matrix3d& a, Eigen::Vector3d& b) {
  a.setZero();
  if (model == EllipsoidModel::kGeneral) {
    a << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
    b << p(6), p(7), p(8);
  } else {
    a.diagonal() << p(0), p(1), p(2);
    b << p(3), p(4), p(5);
  }
}

// Fits y^T A y + 2 b^T y = 1 to normalised points y (centred near the origin).
RawFit fitQuadric(const std::vector<Eigen::Vector3d>& y, EllipsoidModel model, double max_condition) {
  RawFit out;
  const int cols = model == EllipsoidModel::kGeneral ? 9 : 6;
  Eigen::MatrixXd dtd = Eigen::MatrixXd::Zero(cols, cols);
  Eigen::VectorXd dt1 = Eigen::VectorXd::Zero(cols);
  Eigen::VectorXd row(cols);
  for (const auto& p : y) {
    const double X = p.x(), Y = p.y(), Z = p.z();
    if (model == EllipsoidModel::kGeneral) {
      row << X * X, Y * Y, Z * Z, 2 * X * Y, 2 * X * Z, 2 * Y * Z, 2 * X, 2 * Y, 2 * Z;
    } else {
      row << X * X, Y * Y, Z * Z, 2 * X, 2 * Y, 2 * Z;
    }
    dtd.noalias() += row * row.transpose();
    dt1 += row;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(dtd);
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(cols - 1);
  out.condition = lmin > 0 ? std::sqrt(lmax / lmin) : INFINITY;
  if (!(out.condition <= max_condition)) {
    out.error = "the points do not determine an ellipsoid (design matrix condition " +
                fmt(out.condition) + " > " + fmt(max_condition) +
                "): turn the sensor through more orientations";
    return out;
  }
  const Eigen::MatrixXd dtd_inv =
      es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  const Eigen::VectorXd p = dtd_inv * dt1;
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  unpack(p, model, a, b);
  // How well the data pin the centre down: parameter covariance sigma^2 (D'D)^-1 of the
  // linear problem, carried to the centre -A^-1 b by a numerical Jacobian. A cap of
  // orientations fits any of many ellipsoids: the centre is then uncertain.
  const double dof = static_cast<double>(y.size()) - cols;
  if (dof > 0) {
    double sse = 0;
    for (const auto& q : y) {
      const double X = q.x(), Y = q.y(), Z = q.z();
      const double f = X * (a.row(0).dot(q)) + Y * (a.row(1).dot(q)) + Z * (a.row(2).dot(q)) +
                       2 * b.dot(Eigen::Vector3d(X, Y, Z)) - 1.0;
      sse += f * f;
    }
    const Eigen::MatrixXd cov_p = (sse / dof) * dtd_inv;
    Eigen::MatrixXd jac(3, cols);
    const Eigen::Vector3d c0 = -a.fullPivLu().solve(b);
    for (int k = 0; k < cols; ++k) {
      const double h = 1e-6 * std::max(1.0, std::fabs(p(k)));
      Eigen::VectorXd pk = p;
      pk(k) += h;
      Eigen::Matrix3d ak;
      Eigen::Vector3d bk;
      unpack(pk, model, ak, bk);
      jac.col(k) = (-ak.fullPivLu().solve(bk) - c0) / h;
    }
    const Eigen::Matrix3d cov_c = jac * cov_p * jac.transpose();
    out.centre_std = std::sqrt(std::max(0.0, cov_c.trace()));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ea(a);
  if (!(ea.eigenvalues().minCoeff() > 0)) {
    out.error = "the fitted quadric is not an ellipsoid (eigenvalues " +
                fmt(ea.eigenvalues()(0)) + ", " + fmt(ea.eigenvalues()(1)) + ", " +
                fmt(ea.eigenvalues()(2)) + "): data too noisy or orientations too few";
    return out;
  }
  out.centre = -a.llt().solve(b);
  const double k = 1.0 + out.centre.dot(a * out.centre);
  if (!(k > 0)) {
    out.error = "the fitted quadric is empty";
    return out;
  }
  out.to_unit = sqrtSpd(a / k);
  out.ok = true;
  return out;
}

}  // namespace

double magnitudeSpreadPct(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& offset,
                          const Eigen::Matrix3d& matrix) {
  if (points.empty()) return 0.0;
  double s = 0, s2 = 0;
  for (const auto& x : points) {
    const double m = (matrix * (x - offset)).norm();
    s += m;
    s2 += m * m;
  }
  const double n = static_cast<double>(points.size());
  const double mean = s / n;
  const double var = std::max(0.0, s2 / n - mean * mean);
  return mean > 0 ? 100.0 * std::sqrt(var) / mean : 0.0;
}

double estimateNoiseStd(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return 0.0;
  double sum_var = 0;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> d(points.size() - 1);
    for (std::size_t i = 1; i < points.size(); ++i) d[i - 1] = points[i](axis) - points[i - 1](axis);
    const double med = median(d);
    for (double& v : d) v = std::fabs(v - med);
    const double sigma = 1.4826 * median(d) / std::sqrt(2.0);
    sum_var += sigma * sigma;
  }
  return std::sqrt(sum_var / 3.0);
}

EllipsoidFit fitEllipsoid(const std::vector<Eigen::Vector3d>& points, const EllipsoidFitOptions& options) {
  EllipsoidFit fit;
  const std::size_t min_points =
      std::max<std::size_t>(options.min_points, options.model == EllipsoidModel::kGeneral ? 9 : 6);
  if (points.size() < min_points) {
    fit.error = "too few points for an ellipsoid fit: " + std::to_string(points.size()) +
                " < " + std::to_string(min_points);
    return fit;
  }
  for (const auto& p : points) {
    if (!p.allFinite()) {
      fit.error = "a point is not finite (NaN or inf)";
      return fit;
    }
  }
  fit.raw_magnitude_spread_pct = magnitudeSpreadPct(points, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());

  // Normalisation: centre on the mean, unit RMS distance.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(points.size());
  const double scale = std::sqrt(cov.trace());

  // Coverage checks on the principal spreads.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ec(cov);
  const Eigen::Vector3d principal_std = ec.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const double noise = options.noise_std > 0 ? options.noise_std
                       : options.time_series ? estimateNoiseStd(points) : 0.0;
  fit.spread_ratio = principal_std(2) > 0 ? principal_std(0) / principal_std(2) : 0.0;
  fit.motion_snr = noise > 0 ? principal_std(2) / noise : INFINITY;
  // The difference-based noise is only a noise figure when the motion between samples is
  // small (a smooth time series); for points in random order it measures the spread.
  const bool noise_valid = noise > 0 && fit.motion_snr >= options.min_motion_snr;
  double rms_norm = 0;
  for (const auto& p : points) rms_norm += p.squaredNorm();
  rms_norm = std::sqrt(rms_norm / static_cast<double>(points.size()));
  const double relative_spread = rms_norm > 0 ? principal_std(2) / rms_norm : 0.0;
  if (!(scale > 0) || relative_spread < options.min_relative_spread) {
    fit.error = "the sensor barely moved: the largest spread of the readings " + fmt(principal_std(2)) +
                " is " + fmt(100 * relative_spread) + " % of their RMS magnitude (need " +
                fmt(100 * options.min_relative_spread) + " %): turn it through all orientations";
    return fit;
  }
  if (fit.spread_ratio < options.min_spread_ratio ||
      (noise_valid && principal_std(0) / noise < 0.5 * options.min_motion_snr)) {
    fit.error = "the points do not span enough orientations: they lie close to a plane "
                "(smallest/largest principal spread " + fmt(fit.spread_ratio) + ", need " +
                fmt(options.min_spread_ratio) +
                (noise_valid ? ", smallest spread " + fmt(principal_std(0) / noise) + " x the noise, need " +
                                   fmt(0.5 * options.min_motion_snr)
                             : std::string()) +
                "); rotating about one axis only is not enough, turn the sensor about all axes";
    return fit;
  }

  std::vector<Eigen::Vector3d> y;
  y.reserve(points.size());
  for (const auto& p : points) y.push_back((p - mean) / scale);
  RawFit raw = fitQuadric(y, options.model, options.max_condition);
  if (!raw.ok) {
    fit.error = raw.error;
    return fit;
  }

  // Outliers: drop points whose radial residual is beyond outlier_sigma robust sigmas and
  // refit, judging all points again with the new fit, until the inlier set is stable
  // (at most max_rounds refits: spikes bias the first fit and hide each other).
  std::vector<bool> keep(points.size(), true);
  if (options.outlier_sigma > 0) {
    constexpr int kMaxRounds = 3;
    for (int round = 0; round < kMaxRounds; ++round) {
      std::vector<double> r(y.size());
      for (std::size_t i = 0; i < y.size(); ++i) r[i] = (raw.to_unit * (y[i] - raw.centre)).norm() - 1.0;
      const double med = median(r);
      std::vector<double> dev(r.size());
      for (std::size_t i = 0; i < r.size(); ++i) dev[i] = std::fabs(r[i] - med);
      const double sigma = 1.4826 * median(dev);
      if (!(sigma > 0)) break;
      std::vector<bool> next(y.size());
      std::vector<Eigen::Vector3d> inliers;
      inliers.reserve(y.size());
      for (std::size_t i = 0; i < y.size(); ++i) {
        next[i] = dev[i] <= options.outlier_sigma * sigma;
        if (next[i]) inliers.push_back(y[i]);
      }
      if (next == keep) break;
      keep = next;
      if (inliers.size() < min_points) {
        fit.error = "too few points left after dropping outliers";
        return fit;
      }
      raw = fitQuadric(inliers, options.model, options.max_condition);
      if (!raw.ok) {
        fit.error = raw.error + " (after dropping outliers)";
        return fit;
      }
    }
    fit.outliers_dropped = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), false));
  }
  fit.condition = raw.condition;
  {
    // Offset uncertainty relative to the mean radius (both in normalised units).
    double r = 0;
    for (std::size_t i = 0; i < y.size(); ++i)
      if (keep[i]) r += (y[i] - raw.centre).norm();
    r /= static_cast<double>(points.size() - fit.outliers_dropped);
    fit.offset_uncertainty = r > 0 ? raw.centre_std / r : INFINITY;
  }
  if (options.max_offset_uncertainty > 0 && !(fit.offset_uncertainty <= options.max_offset_uncertainty)) {
    fit.error = "the points do not span enough orientations to pin the offset down: its uncertainty is " +
                fmt(100 * fit.offset_uncertainty) + " % of the field (at most " +
                fmt(100 * options.max_offset_uncertainty) +
                " %); turn the sensor through more orientations (both sides of every axis)";
    return fit;
  }
  fit.points_used = points.size() - fit.outliers_dropped;

  // Back to input units: calibrated = matrix (x - offset).
  fit.offset = mean + scale * raw.centre;
  const Eigen::Matrix3d unit_matrix = raw.to_unit / scale;  // maps onto radius 1
  std::vector<Eigen::Vector3d> used;
  used.reserve(fit.points_used);
  double raw_radius = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!keep[i]) continue;
    used.push_back(points[i]);
    raw_radius += (points[i] - fit.offset).norm();
  }
  raw_radius /= static_cast<double>(used.size());
  double unit_radius = 0;
  for (const auto& p : used) unit_radius += (unit_matrix * (p - fit.offset)).norm();
  unit_radius /= static_cast<double>(used.size());
  const double target = options.target_radius > 0 ? options.target_radius : raw_radius;
  fit.matrix = unit_matrix * (target / unit_radius);
  fit.radius = target;
  fit.magnitude_spread_pct = magnitudeSpreadPct(used, fit.offset, fit.matrix);
  if (!fit.matrix.allFinite() || !fit.offset.allFinite()) {
    fit.error = "the fit is not finite";
    return fit;
  }
  if (options.max_residual_spread_pct > 0 && fit.magnitude_spread_pct > options.max_residual_spread_pct) {
    fit.error = "the readings do not lie on an ellipsoid: after the fit their magnitude still spreads " +
                fmt(fit.magnitude_spread_pct) + " % (at most " + fmt(options.max_residual_spread_pct) +
                " %): a still board with a noisy sensor, or a field that changed during the recording";
    return fit;
  }
  fit.ok = true;
  return fit;
}

}  // namespace calibration
}  // namespace imu_fusion
