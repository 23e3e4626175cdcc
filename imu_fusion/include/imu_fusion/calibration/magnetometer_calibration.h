// Magnetometer calibration (thesis 3.4.3): hard iron from the per-axis extremes, and
// hard + soft iron from the ellipsoid fit (ellipsoid_fit.h); heading sweep analysis to
// check a calibration on a level rotation.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "imu_fusion/calibration/ellipsoid_fit.h"

namespace imu_fusion {
namespace calibration {

// Thesis hard-iron method: offset = (max + min) / 2 per axis, plus per-axis gains that
// make the three half-ranges equal to their mean (a diagonal soft-iron guess), so the
// calibrated values keep the input's unit and size. The result is reported in an
// EllipsoidFit (diagonal matrix). Needs min_points points, a largest half-range of at
// least 5 % of the RMS magnitude (the board moved), every half-range at least 0.3 x the
// largest (no axis that never pointed along the field) and, for a smooth time series,
// at least min_motion_snr x the noise (estimated from successive differences); refused
// too when the calibrated magnitude still spreads more than 10 %.
EllipsoidFit fitHardIronMinMax(const std::vector<Eigen::Vector3d>& points,
                               std::size_t min_points = 50, double min_motion_snr = 30.0);

// Options the magnetometer tools use: a time series of at least 50 points, general
// (hard + soft iron) model, magnitude preserved.
EllipsoidFitOptions magnetometerFitOptions();

// Angle of the horizontal part of a field vector in the sensor's x-y plane, atan2(y, x),
// radians. With the board level, the compass heading changes by minus this angle.
double horizontalFieldAngleRad(const Eigen::Vector3d& field);

// How an angle time series sweeps: unwrapped (steps above pi taken as wraps), the net
// sweep end - start, and the largest reversal against the net direction (the largest
// drop of the running extreme), both radians.
struct AngleSweep {
  std::vector<double> unwrapped_rad;
  double net_sweep_rad = 0.0;
  double max_reversal_rad = 0.0;
  // Monotonic to within max_reversal_allowed_rad and covering at least min_sweep_rad.
  bool coversMonotonically(double min_sweep_rad, double max_reversal_allowed_rad) const;
};
AngleSweep analyzeAngleSweep(const std::vector<double>& angles_rad);

}  // namespace calibration
}  // namespace imu_fusion
