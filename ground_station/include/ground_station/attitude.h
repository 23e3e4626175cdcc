// Attitude math for the ground station (ROS-free): roll/pitch/yaw of a quaternion, and
// the "raw" angles the thesis's PC program showed beside the filter: roll and pitch
// from the accelerometer alone, yaw from the tilt-compensated magnetometer.
// Conventions (REP 103): body FLU, world ENU, yaw from east counter-clockwise, ZYX
// (yaw-pitch-roll) angles as tf's getRPY: a left bank is negative roll, nose-up is
// negative pitch.
#pragma once
#include <array>

namespace ground_station {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w, x, y, z (body -> world)

constexpr double kRadToDeg = 57.29577951308232;

// ZYX roll, pitch, yaw in radians of a unit quaternion (normalised first; pitch is
// clamped at +-90 degrees when rounding pushes sin above 1).
Vec3 quatToRpy(const Quat& q);

// Roll and pitch from the specific force f (m/s^2, body FLU; at rest f = +g up).
// false when |f| is too small to say (free fall) or not finite.
bool accelRollPitch(const Vec3& f_mps2, double* roll_rad, double* pitch_rad);

// Yaw (ENU, radians in (-pi, pi]) of the magnetometer reading m (any unit, body FLU)
// levelled with roll and pitch, plus the declination (east positive: magnetic north is
// declination east of true north). false when the horizontal field is too small.
bool magYaw(const Vec3& m, double roll_rad, double pitch_rad, double declination_rad, double* yaw_rad);

}  // namespace ground_station

namespace ground_station {

// Local ENU metres of (lat, lon, alt) around an origin, on the WGS 84 ellipsoid's
// tangent plane at the origin (meridian and prime-vertical radii of the origin's
// latitude): good to centimetres within a few kilometres, the size of an RC flight.
Vec3 geodeticToLocalEnu(double lat_deg, double lon_deg, double alt_m, double lat0_deg, double lon0_deg,
                        double alt0_m);

}  // namespace ground_station
