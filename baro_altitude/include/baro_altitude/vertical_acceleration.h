// Vertical acceleration from an orientation and the accelerometer's specific force:
// the process input of the altitude filter (use_imu).
//
// REP 103/145: orientation q rotates body (FLU) vectors into the ENU world; the
// accelerometer measures specific force f = a - g_vector (+9.81 m/s^2 up at rest).
// The up component of R(q) f is the third row of R(q) times f; subtracting g
// leaves the vertical acceleration, positive up.
#ifndef BARO_ALTITUDE_VERTICAL_ACCELERATION_H
#define BARO_ALTITUDE_VERTICAL_ACCELERATION_H

#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

// q = (w, x, y, z), any norm > 0 (normalised here). Returns false for a degenerate
// or non-finite quaternion (the output is then left untouched).
template <typename Scalar>
inline bool verticalAccelerationEnu(Scalar qw, Scalar qx, Scalar qy, Scalar qz, Scalar fx, Scalar fy, Scalar fz,
                                    Scalar gravity_mps2, Scalar& accel_up_mps2) {
  const Scalar n2 = qw * qw + qx * qx + qy * qy + qz * qz;
  if (!isFinite(n2) || !(n2 > Scalar(0.25)) || !isFinite(fx) || !isFinite(fy) || !isFinite(fz)) return false;
  const Scalar s = Scalar(2) / n2;  // 2/|q|^2 normalises the rotation matrix terms
  const Scalar r20 = s * (qx * qz - qw * qy);
  const Scalar r21 = s * (qy * qz + qw * qx);
  const Scalar r22 = Scalar(1) - s * (qx * qx + qy * qy);
  accel_up_mps2 = r20 * fx + r21 * fy + r22 * fz - gravity_mps2;
  return true;
}

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_VERTICAL_ACCELERATION_H
