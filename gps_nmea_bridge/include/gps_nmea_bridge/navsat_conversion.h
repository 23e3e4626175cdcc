// ROS-free rules that turn a Fix into what sensor_msgs/NavSatFix, TwistStamped and
// TimeReference carry: status, service, ellipsoidal altitude, covariance, ENU velocity.
// Kept apart from the node so that every rule is unit-tested without ROS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "gps_nmea_bridge/epoch_assembler.h"

namespace gps_nmea {

// Same numbers as sensor_msgs/NavSatStatus and NavSatFix.
enum NavStatus : int8_t { kNoFix = -1, kFix = 0, kSbasFix = 1, kGbasFix = 2 };
enum NavService : uint16_t { kServiceGps = 1, kServiceGlonass = 2, kServiceCompass = 4,
                             kServiceGalileo = 8 };
enum CovarianceType : uint8_t { kCovUnknown = 0, kCovApproximated = 1, kCovDiagonalKnown = 2,
                                kCovKnown = 3 };

struct ConversionConfig {
  // User equivalent range error (1 sigma) per kind of fix: position sigma = DOP * UERE.
  double uere_m = 4.0;             // autonomous GNSS
  double uere_dgps_m = 1.0;        // DGPS / SBAS (GGA quality 2 and 9)
  double uere_rtk_float_m = 0.5;   // quality 5
  double uere_rtk_fixed_m = 0.05;  // quality 4
};

struct NavSatResult {
  NavStatus status = kNoFix;
  uint16_t service = 0;
  // Latitude/longitude in degrees and altitude in m above the WGS 84 ellipsoid; NaN
  // where not available (no fix: all NaN, never a stale position).
  double latitude_deg, longitude_deg, altitude_m;
  std::array<double, 9> covariance{};  // ENU, row-major, m^2
  CovarianceType covariance_type = kCovUnknown;
  bool altitude_is_msl = false;  // no geoid separation known: altitude is above MSL
};

// Status from the fix quality, mode and position. GGA quality 6 (dead reckoning),
// 7 (manual) and 8 (simulator) are not satellite fixes: STATUS_NO_FIX.
NavStatus nav_status_of(const Fix& fix);
// Service bits from the systems the fix names; GPS when none are named (every
// receiver in practice uses GPS; a GN talker without GSA ids says nothing more).
uint16_t nav_service_of(const Fix& fix);

// `geoid_sep_m`: the separation to use when the fix has none (from a previous epoch or
// a geoid model); empty: report MSL and set altitude_is_msl.
NavSatResult to_navsat(const Fix& fix, const ConversionConfig& config,
                       const std::optional<double>& fallback_geoid_sep_m);

// Velocity over ground in ENU (x east, y north), m/s, from speed and course in degrees
// clockwise from true north; empty unless both are known and the fix is valid.
struct EnuVelocity {
  double east_mps = 0.0;
  double north_mps = 0.0;
};
std::optional<EnuVelocity> enu_velocity(const Fix& fix);

// Variance given to what a message has a field for but the receiver does not measure
// (roll and pitch of a GPS heading, vertical and angular velocity): large enough that a
// filter fusing the field learns nothing from it.
constexpr double kUnmeasuredVariance = 1.0e6;

// Parameters of the heading, course and velocity outputs (README: parameters).
struct MotionConfig {
  double heading_stddev_rad = 0.02;   // HDT/THS heading, 1 sigma (NMEA carries none)
  double velocity_stddev_mps = 0.1;   // horizontal velocity per axis, 1 sigma (NMEA carries none)
  double course_min_speed_mps = 1.0;  // course over ground only at or above this speed
};

// A bearing in degrees clockwise from true north as a REP 103 ENU yaw: radians
// counter-clockwise from east, in (-pi, pi].
double enu_yaw_rad(double bearing_deg);

struct Yaw {
  double yaw_rad = 0.0;       // ENU
  double variance_rad2 = 0.0;
};
// The true heading (HDT, or THS of a valid mode) as ENU yaw, variance
// heading_stddev_rad^2; empty when the epoch has none.
std::optional<Yaw> heading_yaw(const Fix& fix, const MotionConfig& config);
// The course over ground (RMC/VTG) as ENU yaw when the fix is valid and the speed at
// least course_min_speed_mps; variance (velocity_stddev_mps / speed)^2, the angle a
// velocity error across the track turns it by.
std::optional<Yaw> course_yaw(const Fix& fix, const MotionConfig& config);
// ENU velocity covariance (row-major 3x3, m^2/s^2) of enu_velocity(): velocity_stddev_mps^2
// east and north, kUnmeasuredVariance up (NMEA has no vertical speed).
std::array<double, 9> velocity_covariance_enu(const MotionConfig& config);

// UTC date + time of day to seconds since the Unix epoch; empty without a date.
std::optional<double> unix_time_s(const Fix& fix);

}  // namespace gps_nmea
