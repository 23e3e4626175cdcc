#include "ground_station/attitude.h"

#include <cmath>

namespace ground_station {

Vec3 quatToRpy(const Quat& q_in) {
  const double n = std::sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
  if (!(n > 0.0) || !std::isfinite(n)) return {NAN, NAN, NAN};
  const double w = q_in[0] / n, x = q_in[1] / n, y = q_in[2] / n, z = q_in[3] / n;
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  double s = 2.0 * (w * y - z * x);
  if (s > 1.0) s = 1.0;
  if (s < -1.0) s = -1.0;
  const double pitch = std::asin(s);
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, pitch, yaw};
}

bool accelRollPitch(const Vec3& f, double* roll_rad, double* pitch_rad) {
  const double n = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  // below 0.1 g the direction of the specific force says nothing about gravity
  if (!std::isfinite(n) || n < 0.98) return false;
  // f_body = g (-sin(pitch), sin(roll) cos(pitch), cos(roll) cos(pitch))
  *roll_rad = std::atan2(f[1], f[2]);
  *pitch_rad = std::atan2(-f[0], std::sqrt(f[1] * f[1] + f[2] * f[2]));
  return true;
}

bool magYaw(const Vec3& m, double roll, double pitch, double declination_rad, double* yaw_rad) {
  if (!std::isfinite(m[0]) || !std::isfinite(m[1]) || !std::isfinite(m[2]) || !std::isfinite(roll) ||
      !std::isfinite(pitch))
    return false;
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  // h = Ry(pitch) Rx(roll) m: the field in the frame that only differs from ENU by yaw
  const double hx = m[0] * cp + (m[1] * sr + m[2] * cr) * sp;
  const double hy = m[1] * cr - m[2] * sr;
  const double h = std::hypot(hx, hy);
  const double total = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  if (!(total > 0.0) || h < 1e-3 * total) return false;
  // magnetic north lies at ENU angle pi/2 - declination; in the levelled body frame it
  // appears at atan2(hy, hx) = (pi/2 - declination) - yaw
  double yaw = M_PI / 2.0 - declination_rad - std::atan2(hy, hx);
  yaw = std::remainder(yaw, 2.0 * M_PI);
  if (yaw <= -M_PI) yaw += 2.0 * M_PI;
  *yaw_rad = yaw;
  return true;
}

}  // namespace ground_station

namespace ground_station {

Vec3 geodeticToLocalEnu(double lat_deg, double lon_deg, double alt_m, double lat0_deg, double lon0_deg,
                        double alt0_m) {
  constexpr double a = 6378137.0, e2 = 6.69437999014e-3;
  const double lat0 = lat0_deg * M_PI / 180.0;
  const double s = std::sin(lat0);
  const double d = 1.0 - e2 * s * s;
  const double n_radius = a / std::sqrt(d);
  const double m_radius = a * (1.0 - e2) / (d * std::sqrt(d));
  double dlon = lon_deg - lon0_deg;
  if (dlon > 180.0) dlon -= 360.0;
  if (dlon < -180.0) dlon += 360.0;
  const double east = dlon * M_PI / 180.0 * (n_radius + alt0_m) * std::cos(lat0);
  const double north = (lat_deg - lat0_deg) * M_PI / 180.0 * (m_radius + alt0_m);
  return {east, north, alt_m - alt0_m};
}

}  // namespace ground_station
