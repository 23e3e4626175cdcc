// Standard gravity g_n (exact by definition), m/s^2: the one gravity constant of the
// estimators. The orientation filters, the navigation filter and the calibration tools
// default to it; each takes a local value as a parameter (`gravity_mps2`; the navigation
// filter can also use WGS 84 normal gravity at its datum).
//
// Portable: a constant only (the orientation core includes it on the MCU).
#pragma once

namespace imu_fusion {

constexpr double kStandardGravityMps2 = 9.80665;

}  // namespace imu_fusion
