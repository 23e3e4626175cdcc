// The board's own estimate: the cooked fields of D frames (board-protocol.md section 4,
// thesis table 10), taken in groups, checked and brought into REP 103 units and axes.
// A group (an attitude, a fix, a velocity, ...) is usable only when every field of it is
// in the frame and in range; otherwise it is counted and left out. No heap, no ROS.
#pragma once

#include <cstdint>
#include <string_view>

#include "imu_board_driver/data_fields.h"

namespace imu_board {

// One group of cooked fields, published on one topic.
enum class EstimatePart : uint8_t {
  kQuaternion,     // q1..q4: filtered orientation
  kEuler,          // x_c, y_c, z_c: filtered roll, pitch, yaw
  kEulerRaw,       // x, y, z: roll, pitch, yaw from accelerometer and magnetometer alone
  kFix,            // latG, lonG, altG
  kHdop,           // hdop (sizes the fix's covariance)
  kBaroAltitude,   // altP
  kPosition,       // px, py, pz
  kVelocity,       // vx, vy, vz
  kIncrement,      // dx, dy, dz
  kCount
};
constexpr int kEstimatePartCount = static_cast<int>(EstimatePart::kCount);

// Why a group was left out.
enum class EstimateDrop : uint8_t {
  kIncomplete,  // some of its fields missing (absent, or unparsable / NaN in the frame)
  kOutOfRange,  // every field there, a value impossible (|pitch| > pi/2, |q| far from 1, ...)
  kCount
};
constexpr int kEstimateDropCount = static_cast<int>(EstimateDrop::kCount);

// Name of a group for diagnostics ("quaternion", "fix", ...).
const char* estimatePartName(EstimatePart part);

// Validity bounds; values outside are refused, not clipped.
struct EstimateLimits {
  double angle_slack_rad = 0.002;    // mrad rounding over +-pi (roll, yaw) and +-pi/2 (pitch)
  double quaternion_norm_tol = 0.1;  // | |q| - 1 | at most this, then normalised
  double altitude_min_m = -1000.0;   // altG, altP
  double altitude_max_m = 50000.0;
  double hdop_max = 99.99;           // HDOP (after the protocol's factor 1/100)
  double position_max_m = 1e7;       // |px|, |py|, |pz|
  double velocity_max_mps = 1000.0;  // |vx|, |vy|, |vz|
  double increment_max_m = 1e4;      // |dx|, |dy|, |dz|
};

// The checked estimate of one frame; a member is meaningful only when its part is valid.
struct BoardEstimate {
  uint32_t valid = 0;           // bit per EstimatePart
  double q_wxyz[4] = {1, 0, 0, 0};  // body (imu_link) to ENU, unit, w first
  double euler_rad[3] = {};     // roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll), body to ENU
  double euler_raw_rad[3] = {};
  double lat_deg = 0, lon_deg = 0, alt_msl_m = 0;
  double hdop = 0;              // unitless (the protocol sends it times 100)
  double baro_altitude_m = 0;   // altP, above mean sea level by the board's own reference
  double position_enu_m[3] = {};   // px.. in the board's world, turned into ENU
  double velocity_enu_mps[3] = {};
  double increment_enu_m[3] = {};

  static constexpr uint32_t bit(EstimatePart p) { return uint32_t{1} << static_cast<int>(p); }
  bool has(EstimatePart p) const { return (valid & bit(p)) != 0; }
};

// Groups left out, by group and reason.
struct EstimateDrops {
  uint64_t count[kEstimatePartCount][kEstimateDropCount] = {};
  uint64_t& at(EstimatePart p, EstimateDrop d) {
    return count[static_cast<int>(p)][static_cast<int>(d)];
  }
  uint64_t total() const;
};

// Reads every cooked group of a frame into out (reset first); a group with some but not
// all of its fields, or with a value outside limits, is counted in drops and not valid.
// A group none of whose fields is in the frame is simply absent (not counted).
// Angles arrive in mrad, hdop times 100; the board's world (X north, Y east, Z up) is
// turned into ENU (x east, y north, z up).
void extractBoardEstimate(const DataFields& fields, const EstimateLimits& limits,
                          BoardEstimate& out, EstimateDrops& drops);

// Unit quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll).
void quaternionFromEuler(const double rpy[3], double q_wxyz[4]);
// Roll, pitch, yaw of a unit quaternion, the inverse of quaternionFromEuler.
void eulerFromQuaternion(const double q_wxyz[4], double rpy[3]);

// NavSatFix covariance (ENU, m^2, row-major 3x3) from HDOP, as gps_nmea_bridge does
// without VDOP: east = north = (HDOP UERE)^2 / 2, up = (2 HDOP UERE)^2.
void covarianceFromHdop(double hdop, double uere_m, double covariance[9]);

// Geoid separation (field 11) of a GGA sentence ("$GPGGA,...", any talker); false when
// the sentence is not a GGA or the field is empty or not a number.
bool ggaGeoidSeparation(std::string_view sentence, double& separation_m);

}  // namespace imu_board
