// Quaternion, 3-vector and Euler-angle utilities of the portable orientation core.
//
// Conventions (thesis 3.1): a quaternion q = [w, x, y, z] with w the scalar part; an
// orientation quaternion maps a vector from the sensor frame into the earth frame:
// v_earth = q * v_sensor * conj(q). Euler angles are roll/pitch/yaw in the XYZ
// convention of thesis eq. 3.8: rotate about the fixed X axis by roll, then about the
// fixed Y axis by pitch, then about the fixed Z axis by yaw, i.e. q = qz(yaw) qy(pitch)
// qx(roll) (eqs. 3.9, 3.10 written as an operator product).
//
// Portable: no heap, no exceptions, no iostream; only <cmath>. Scalar is float (MCU)
// or double (host).
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct Vec3 {
  S x{0}, y{0}, z{0};
  constexpr Vec3() = default;
  constexpr Vec3(S x_, S y_, S z_) : x(x_), y(y_), z(z_) {}
  static Vec3 fromArray(const S* a) { return Vec3(a[0], a[1], a[2]); }
  Vec3 operator+(const Vec3& o) const { return Vec3(x + o.x, y + o.y, z + o.z); }
  Vec3 operator-(const Vec3& o) const { return Vec3(x - o.x, y - o.y, z - o.z); }
  Vec3 operator-() const { return Vec3(-x, -y, -z); }
  Vec3 operator*(S s) const { return Vec3(x * s, y * s, z * s); }
  Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  S dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  Vec3 cross(const Vec3& o) const {
    return Vec3(y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x);
  }
  S squaredNorm() const { return x * x + y * y + z * z; }
  S norm() const { return sm::sqrt(squaredNorm()); }
  // x - x is 0 for a finite x and NaN for +-Inf or NaN, so one comparison of the sum
  // tests all three components (one branch instead of three; exact, no overflow).
  bool isFinite() const { return ((x - x) + (y - y)) + (z - z) == S(0); }
  // Unit vector; the zero vector stays zero (callers check the norm first).
  Vec3 normalized() const {
    const S n = norm();
    return n > S(0) ? (*this) * (S(1) / n) : Vec3();
  }
};

template <typename S>
struct Quat {
  S w{1}, x{0}, y{0}, z{0};
  constexpr Quat() = default;
  constexpr Quat(S w_, S x_, S y_, S z_) : w(w_), x(x_), y(y_), z(z_) {}

  static Quat identity() { return Quat(); }
  // The pure quaternion (0, v) of a vector.
  static Quat pure(const Vec3<S>& v) { return Quat(S(0), v.x, v.y, v.z); }
  // Rotation by angle_rad about a unit axis.
  static Quat fromAxisAngle(const Vec3<S>& axis, S angle_rad) {
    const S h = angle_rad * S(0.5);
    const S s = sm::sin(h);
    return Quat(sm::cos(h), axis.x * s, axis.y * s, axis.z * s);
  }
  // Exponential map of a rotation vector (axis * angle), exact for any angle.
  static Quat fromRotationVector(const Vec3<S>& v) {
    const S angle = v.norm();
    if (angle < S(1e-9)) return Quat(S(1), v.x * S(0.5), v.y * S(0.5), v.z * S(0.5)).normalized();
    return fromAxisAngle(v * (S(1) / angle), angle);
  }
  // Same as fromRotationVector, with a Taylor series below 0.5 rad (error < 1e-9 rad,
  // no sin/cos in the per-sample hot path).
  IMU_FUSION_HOT_INLINE static Quat fromRotationVectorFast(const Vec3<S>& v) {
    const S t2 = v.squaredNorm();
    if (t2 > S(0.25)) return fromRotationVector(v);
    const S c = S(1) - t2 * (S(1) / 8 - t2 * (S(1) / 384 - t2 * (S(1) / 46080)));
    const S s = S(0.5) - t2 * (S(1) / 48 - t2 * (S(1) / 3840 - t2 * (S(1) / 645120)));
    return Quat(c, v.x * s, v.y * s, v.z * s);
  }
  static Quat aboutZ(S angle_rad) { return Quat(sm::cos(angle_rad / 2), 0, 0, sm::sin(angle_rad / 2)); }

  IMU_FUSION_HOT_INLINE Quat operator*(const Quat& o) const {
    return Quat(w * o.w - x * o.x - y * o.y - z * o.z,
                w * o.x + x * o.w + y * o.z - z * o.y,
                w * o.y - x * o.z + y * o.w + z * o.x,
                w * o.z + x * o.y - y * o.x + z * o.w);
  }
  Quat operator+(const Quat& o) const { return Quat(w + o.w, x + o.x, y + o.y, z + o.z); }
  Quat operator*(S s) const { return Quat(w * s, x * s, y * s, z * s); }
  Quat conjugate() const { return Quat(w, -x, -y, -z); }
  // The vector part.
  Vec3<S> vec() const { return Vec3<S>(x, y, z); }
  S norm() const { return sm::sqrt(w * w + x * x + y * y + z * z); }
  bool isFinite() const { return ((w - w) + (x - x)) + ((y - y) + (z - z)) == S(0); }  // as Vec3's
  Quat normalized() const {
    const S n = norm();
    if (!(n > S(0)) || !sm::isFinite(n)) return Quat();
    const S inv = S(1) / n;
    return Quat(w * inv, x * inv, y * inv, z * inv);
  }
  // v' = q (0, v) conj(q), as v + 2 w (u x v) + 2 u x (u x v) with u the vector part.
  IMU_FUSION_HOT_INLINE Vec3<S> rotate(const Vec3<S>& v) const {
    const Vec3<S> u(x, y, z);
    const Vec3<S> t = u.cross(v) * S(2);
    return v + t * w + u.cross(t);
  }
  // conj(q) v q: the earth-to-sensor direction.
  IMU_FUSION_HOT_INLINE Vec3<S> rotateInverse(const Vec3<S>& v) const { return conjugate().rotate(v); }
};

template <typename S>
struct Euler {
  S roll_rad{0}, pitch_rad{0}, yaw_rad{0};
};

template <typename S>
constexpr S pi() { return S(3.14159265358979323846); }

// Wraps an angle into [-pi, pi).
template <typename S>
S wrapAngle(S a) {
  if (!sm::isFinite(a)) return S(0);
  if (a >= -pi<S>() && a < pi<S>()) return a;
  a = sm::fmod(a + pi<S>(), S(2) * pi<S>());
  if (a < S(0)) a += S(2) * pi<S>();
  return a - pi<S>();
}

template <typename S>
S clampValue(S v, S lo, S hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Thesis eq. 3.8; asin argument clamped so that |pitch| = 90 deg never gives NaN.
template <typename S>
Euler<S> eulerFromQuat(const Quat<S>& q) {
  Euler<S> e;
  e.roll_rad = sm::atan2(S(2) * (q.w * q.x + q.y * q.z), S(1) - S(2) * (q.x * q.x + q.y * q.y));
  e.pitch_rad = sm::asin(clampValue(S(2) * (q.w * q.y - q.z * q.x), S(-1), S(1)));
  e.yaw_rad = sm::atan2(S(2) * (q.w * q.z + q.x * q.y), S(1) - S(2) * (q.y * q.y + q.z * q.z));
  return e;
}

// Thesis eqs. 3.9, 3.10 and the normalisation that follows them.
template <typename S>
Quat<S> quatFromEuler(const Euler<S>& e) {
  const Quat<S> qr(sm::cos(e.roll_rad / 2), sm::sin(e.roll_rad / 2), 0, 0);
  const Quat<S> qp(sm::cos(e.pitch_rad / 2), 0, sm::sin(e.pitch_rad / 2), 0);
  const Quat<S> qy(sm::cos(e.yaw_rad / 2), 0, 0, sm::sin(e.yaw_rad / 2));
  return (qy * qp * qr).normalized();
}

// Rotation (as a quaternion) taking unit vector `from` onto unit vector `to` by the
// shortest arc; antiparallel vectors turn about an axis perpendicular to `from`.
template <typename S>
Quat<S> quatFromTwoVectors(const Vec3<S>& from, const Vec3<S>& to) {
  const S d = from.dot(to);
  if (d < S(-0.999999)) {
    Vec3<S> axis = Vec3<S>(1, 0, 0).cross(from);
    if (axis.squaredNorm() < S(1e-6)) axis = Vec3<S>(0, 1, 0).cross(from);
    return Quat<S>::fromAxisAngle(axis.normalized(), pi<S>());
  }
  const Vec3<S> c = from.cross(to);
  return Quat<S>(S(1) + d, c.x, c.y, c.z).normalized();
}

// Sensor-to-ENU orientation from one accelerometer (specific force, points up at rest)
// and optionally one magnetometer reading: z along the accelerometer, y towards the
// horizontal part of the magnetic field (north), x = y cross z (east). Returns false and
// leaves `out` alone when the inputs are unusable. Without a usable magnetometer the
// heading is chosen as zero (the yaw of the shortest tilt).
template <typename S>
bool quatFromAccMag(const Vec3<S>& acc, const Vec3<S>* mag, Quat<S>* out) {
  if (!acc.isFinite() || acc.squaredNorm() < S(1e-6)) return false;
  const Vec3<S> up = acc.normalized();
  // Tilt only: rotate the measured up direction onto the earth's z axis.
  Quat<S> q = quatFromTwoVectors(up, Vec3<S>(0, 0, 1));
  if (mag != nullptr && mag->isFinite()) {
    const Vec3<S> m_e = q.rotate(*mag);  // field in the tilted-level frame
    const S horiz = sm::sqrt(m_e.x * m_e.x + m_e.y * m_e.y);
    if (horiz > S(1e-3) * mag->norm() && horiz > S(0)) {
      // Heading correction: rotate about z so that the horizontal field points to +y.
      q = Quat<S>::aboutZ(sm::atan2(m_e.x, m_e.y)) * q;
    }
  }
  *out = q.normalized();
  return true;
}

// Angle of rotation of q (0..pi).
template <typename S>
S rotationAngle(const Quat<S>& q) {
  return S(2) * sm::acos(clampValue(sm::fabs(q.w) / q.norm(), S(0), S(1)));
}

// Earth-frame frame conversions of a sensor-to-earth orientation. NWU (x north, y west,
// z up) is the frame the thesis's Mahony and Madgwick's filter work in.
template <typename S>
Quat<S> enuFromNwu(const Quat<S>& q_nwu) {
  // ENU = Rz(+90 deg) NWU: north (x_nwu) becomes +y_enu.
  const S h = S(0.70710678118654752440);
  return Quat<S>(h, 0, 0, h) * q_nwu;
}
template <typename S>
Quat<S> nwuFromEnu(const Quat<S>& q_enu) {
  const S h = S(0.70710678118654752440);
  return Quat<S>(h, 0, 0, -h) * q_enu;
}

}  // namespace orientation
}  // namespace imu_fusion
