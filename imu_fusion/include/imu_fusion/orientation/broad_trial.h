// BROAD trials (Laidig et al. 2021) for offline evaluation on the host: a flat binary
// form written by scripts/broad_hdf5.py (the C++ side has no HDF5 library), running an
// OrientationFilter over a trial, and the dataset's own error metric.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "imu_fusion/orientation/orientation_filter.h"

namespace imu_fusion {
namespace orientation {

struct BroadTrial {
  std::string name;
  double rate_hz = 0;
  std::size_t n = 0;
  // Row-major N x 3 (gyr rad/s, acc m/s^2, mag uT) and N x 4 (opt_quat w,x,y,z).
  std::vector<double> gyr, acc, mag, quat;
  std::vector<std::uint8_t> movement;
};

// Flat file: "BRDFLAT1", uint64 N, double rate, then N rows of 14 little-endian doubles
// gyr[3] acc[3] mag[3] opt_quat[4] movement.
bool loadBroadFlat(const std::string& path, BroadTrial* out, std::string* error);

struct BroadScore {
  double total_rmse_deg = 0, heading_rmse_deg = 0, inclination_rmse_deg = 0;
  std::size_t scored_samples = 0;
};

// The dataset's metric: q_err = q_est * conj(q_ref) in the earth frame; total
// 2 acos|w|, heading 2 atan|z/w|, inclination 2 acos sqrt(w^2 + z^2); RMSE over
// movement samples with a valid reference.
BroadScore scoreBroad(const std::vector<Quat<double>>& estimate, const BroadTrial& trial);

// Runs the filter from a reset over every sample (dt = 1 / rate), the combined
// gyro+acc+mag step unless use_mag is false; one estimate per input sample.
std::vector<Quat<double>> runBroadTrial(OrientationFilter& filter, const BroadTrial& trial, bool use_mag);

}  // namespace orientation
}  // namespace imu_fusion
