// Inputs, outputs and result codes of the INS/GPS/baro navigation core.
// ROS-free: the node converts messages into these structs. Frames: world = local ENU
// around the datum ("map"), body = FLU (base_link), imu = the sensor frame (imu_link).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

namespace imu_fusion {
namespace navigation {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
// Error state: position 3, velocity 3, attitude 3, gyro bias 3, accel bias 3 (the 15 of a
// strapdown INS), plus the barometer's offset 1 and the GPS's slowly varying position
// error 3 (a first-order Gauss-Markov process): without those two the filter treats
// time-correlated errors as white and becomes overconfident.
constexpr int kErrorStates = 19;
using ErrorCovariance = Eigen::Matrix<double, kErrorStates, kErrorStates>;

/// One IMU sample in the imu frame. `orientation_world_imu` is optional (imu/data):
/// when present it initialises the attitude and aids it like an AHRS measurement.
struct ImuSample {
  double t_s = 0.0;
  Vec3 accel_mps2 = Vec3::Zero();   ///< specific force (+g on the up axis at rest)
  Vec3 gyro_rps = Vec3::Zero();
  bool has_orientation = false;
  Quat orientation_world_imu = Quat::Identity();  ///< ENU <- imu
  double orientation_variance_rad2 = -1.0;        ///< per axis; <= 0: unknown -> default
};

/// GPS fix: WGS 84 geodetic, altitude above the ellipsoid, covariance in ENU (m^2).
struct GpsFix {
  double t_s = 0.0;
  double latitude_deg = 0.0, longitude_deg = 0.0, altitude_m = 0.0;
  bool has_fix = true;               ///< NavSatStatus >= STATUS_FIX
  bool covariance_known = false;     ///< false: the configured default stddev is used
  Mat3 covariance_enu_m2 = Mat3::Zero();
};

/// GPS velocity in ENU (geometry_msgs/TwistStamped carries no covariance).
struct GpsVelocity {
  double t_s = 0.0;
  Vec3 velocity_enu_mps = Vec3::Zero();
  double variance_m2ps2 = -1.0;      ///< per axis; <= 0: configured default
};

/// Barometric (or baro+GPS blended) altitude above mean sea level.
struct BaroAltitude {
  double t_s = 0.0;
  double altitude_msl_m = 0.0;       ///< any fixed level: the filter's offset state takes it
  double variance_m2 = -1.0;         ///< <= 0: configured default
};

/// Magnetometer reading in the imu frame, tesla.
struct MagSample {
  double t_s = 0.0;
  Vec3 field_t = Vec3::Zero();
  double variance_t2 = -1.0;         ///< per axis; <= 0: configured default
};

/// What became of an input. Everything except kAccepted/kUsedForInit/kGapBridged
/// means the input did not touch the state.
enum class InputResult : std::uint8_t {
  kAccepted = 0,
  kUsedForInit,          ///< consumed by the initialisation (rest window, first fix)
  kWaitingForInit,       ///< filter not initialised yet, input dropped
  kRejectedNotFinite,    ///< NaN/Inf anywhere in the input
  kRejectedOutOfOrder,   ///< stamp not after the last IMU stamp (duplicate / reordered)
  kRejectedStale,        ///< measurement older (or newer) than the filter time by > max age
  kRejectedNoFix,        ///< GPS says no fix
  kRejectedGate,         ///< Mahalanobis distance beyond the chi-square gate
  kRejectedDisturbed,    ///< magnetic field magnitude far from the reference
  kRejectedLowSpeed,     ///< course over ground not usable below the speed threshold
  kRejectedBadCovariance,///< covariance not positive/finite
  kRejectedNumerical,    ///< the update would have produced a non-finite state
  kRejectedDisabled,     ///< this aid is switched off in the configuration
  kGapBridged,           ///< IMU gap > max: bridged at constant velocity, covariance grown
  kResetTimeJumpBack,    ///< stamp went backwards by more than the tolerance: filter reset
  kResetGpsReacquired,   ///< too many consecutive GPS rejections: position re-seeded from GPS
  kDecimated,            ///< valid, but skipped to keep the aid at its configured rate
  kRejectedImplausible,  ///< finite but impossible: accelerometer clipped or all zero
  kResetBaroReacquired,  ///< too many consecutive baro rejections: baro offset re-seeded
};
constexpr int kInputResultCount = 19;
const char* toString(InputResult r);

inline bool isUsed(InputResult r) {
  return r == InputResult::kAccepted || r == InputResult::kUsedForInit ||
         r == InputResult::kGapBridged || r == InputResult::kResetGpsReacquired ||
         r == InputResult::kResetBaroReacquired;
}

enum class Sensor : std::uint8_t { kImu = 0, kGpsFix, kGpsVelocity, kGpsCourse, kBaro, kMag, kOrientation };
constexpr int kSensorCount = 7;
const char* toString(Sensor s);

/// Per sensor, per result counters (diagnostics, tests).
struct InputCounters {
  std::array<std::array<std::uint64_t, kInputResultCount>, kSensorCount> n{};
  void add(Sensor s, InputResult r) { ++n[static_cast<int>(s)][static_cast<int>(r)]; }
  std::uint64_t get(Sensor s, InputResult r) const {
    return n[static_cast<int>(s)][static_cast<int>(r)];
  }
  std::uint64_t rejected(Sensor s) const;  ///< all results that did not use the input
};

enum class NavPhase : std::uint8_t {
  kWaitingForAttitude = 0,  ///< collecting the rest window / first orientation
  kWaitingForGps,           ///< attitude known, no usable GPS fix yet (no position)
  kRunning,
};
const char* toString(NavPhase p);

}  // namespace navigation
}  // namespace imu_fusion
