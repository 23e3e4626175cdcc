// Euler-angle helpers of the per-angle filters (complementary eq. 3.19 and the per-angle
// Kalman filter): XYZ roll/pitch/yaw as in quaternion.h (eq. 3.8), ENU earth frame.
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/quaternion.h"

namespace imu_fusion {
namespace orientation {

// Euler angle rates from body rates; |cos(pitch)| is kept above a floor so that the
// gimbal lock at pitch = +-90 deg gives large but finite rates.
template <typename S>
Euler<S> eulerRates(const Euler<S>& e, const Vec3<S>& w) {
  const S sr = sm::sin(e.roll_rad), cr = sm::cos(e.roll_rad);
  S cp = sm::cos(e.pitch_rad);
  const S floor = S(1e-3);
  if (sm::fabs(cp) < floor) cp = cp < S(0) ? -floor : floor;
  const S tp = sm::sin(e.pitch_rad) / cp;
  Euler<S> r;
  r.roll_rad = w.x + (sr * w.y + cr * w.z) * tp;
  r.pitch_rad = cr * w.y - sr * w.z;
  r.yaw_rad = (sr * w.y + cr * w.z) / cp;
  return r;
}

// Brings pitch back into [-pi/2, pi/2] (the same orientation with roll and yaw turned
// by pi) and wraps roll and yaw.
template <typename S>
Euler<S> normalizeEuler(Euler<S> e) {
  e.pitch_rad = wrapAngle(e.pitch_rad);
  if (e.pitch_rad > pi<S>() / 2) {
    e.pitch_rad = pi<S>() - e.pitch_rad;
    e.roll_rad += pi<S>();
    e.yaw_rad += pi<S>();
  } else if (e.pitch_rad < -pi<S>() / 2) {
    e.pitch_rad = -pi<S>() - e.pitch_rad;
    e.roll_rad += pi<S>();
    e.yaw_rad += pi<S>();
  }
  e.roll_rad = wrapAngle(e.roll_rad);
  e.yaw_rad = wrapAngle(e.yaw_rad);
  return e;
}

// Roll and pitch of the accelerometer (specific force, up at rest).
template <typename S>
void accAngles(const Vec3<S>& a, S* roll, S* pitch) {
  *roll = sm::atan2(a.y, a.z);
  *pitch = sm::atan2(-a.x, sm::sqrt(a.y * a.y + a.z * a.z));
}

// Tilt-compensated magnetic yaw (ENU: yaw 0 = sensor x pointing east, field north on +y).
template <typename S>
bool magYaw(const Vec3<S>& m, S roll, S pitch, S* yaw) {
  Euler<S> e;
  e.roll_rad = roll;
  e.pitch_rad = pitch;
  const Vec3<S> ml = quatFromEuler(e).rotate(m);
  if (!(ml.x * ml.x + ml.y * ml.y > S(0))) return false;
  *yaw = sm::atan2(ml.x, ml.y);
  return sm::isFinite(*yaw);
}

}  // namespace orientation
}  // namespace imu_fusion
