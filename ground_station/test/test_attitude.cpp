#include <gtest/gtest.h>

#include <cmath>

#include "ground_station/attitude.h"

using namespace ground_station;

namespace {
// q of ZYX roll, pitch, yaw (body -> world)
Quat fromRpy(double r, double p, double y) {
  const double cr = std::cos(r / 2), sr = std::sin(r / 2), cp = std::cos(p / 2), sp = std::sin(p / 2),
               cy = std::cos(y / 2), sy = std::sin(y / 2);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}
// v_body = R^T v_world
Vec3 toBody(const Quat& q, const Vec3& v) {
  const double w = q[0], x = -q[1], y = -q[2], z = -q[3];  // conjugate rotates world -> body
  const double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return {v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)};
}
double wrap(double a) { return std::remainder(a, 2 * M_PI); }
}  // namespace

TEST(Attitude, QuatToRpyRoundTrip) {
  for (double r : {-2.5, -0.6, 0.0, 0.4, 3.0})
    for (double p : {-1.2, -0.3, 0.0, 0.7, 1.4})
      for (double y : {-3.0, -1.0, 0.0, 0.5, 2.9}) {
        const Vec3 rpy = quatToRpy(fromRpy(r, p, y));
        EXPECT_NEAR(wrap(rpy[0] - r), 0, 1e-9);
        EXPECT_NEAR(rpy[1], p, 1e-9);
        EXPECT_NEAR(wrap(rpy[2] - y), 0, 1e-9);
      }
  const Vec3 bad = quatToRpy({0, 0, 0, 0});
  EXPECT_TRUE(std::isnan(bad[0]));
}

TEST(Attitude, AccelAndMagGiveTheTrueAnglesAtRest) {
  const double incl = 66.0 * M_PI / 180, decl = 6.0 * M_PI / 180, b = 50e-6;
  // magnetic north at azimuth decl east of north, pointing down by incl (ENU)
  const Vec3 field{b * std::cos(incl) * std::sin(decl), b * std::cos(incl) * std::cos(decl), -b * std::sin(incl)};
  for (double r : {-0.8, -0.2, 0.0, 0.35, 1.0})
    for (double p : {-1.0, -0.1, 0.0, 0.5})
      for (double y : {-2.8, -1.57, 0.0, 0.3, 1.57, 3.1}) {
        const Quat q = fromRpy(r, p, y);
        const Vec3 f = toBody(q, {0, 0, 9.81});
        const Vec3 m = toBody(q, field);
        double roll, pitch, yaw;
        ASSERT_TRUE(accelRollPitch(f, &roll, &pitch));
        EXPECT_NEAR(roll, r, 1e-9);
        EXPECT_NEAR(pitch, p, 1e-9);
        ASSERT_TRUE(magYaw(m, roll, pitch, decl, &yaw));
        EXPECT_NEAR(wrap(yaw - y), 0, 1e-9) << r << " " << p << " " << y;
      }
}

TEST(Attitude, NoAnswerWithoutGravityOrField) {
  double r, p, y;
  EXPECT_FALSE(accelRollPitch({0.1, 0.2, 0.3}, &r, &p));
  EXPECT_FALSE(accelRollPitch({NAN, 0, 9.8}, &r, &p));
  EXPECT_FALSE(magYaw({0, 0, 0}, 0, 0, 0, &y));
  EXPECT_FALSE(magYaw({0, 0, -4e-5}, 0, 0, 0, &y));  // field straight down: no horizontal part
}

TEST(Attitude, LocalEnu) {
  const Vec3 o = geodeticToLocalEnu(50.0614, 19.9366, 260, 50.0614, 19.9366, 260);
  EXPECT_NEAR(o[0], 0, 1e-9);
  // 0.001 deg of latitude at 50.06 N is 111.23 m (meridian arc); of longitude
  // N cos(lat) pi/180e3 = 6390726 m * 0.641753 * 1.74533e-5 = 71.61 m
  const Vec3 v = geodeticToLocalEnu(50.0624, 19.9376, 270, 50.0614, 19.9366, 260);
  EXPECT_NEAR(v[1], 111.23, 0.05);
  EXPECT_NEAR(v[0], 71.61, 0.02);
  EXPECT_NEAR(v[2], 10.0, 1e-9);
  EXPECT_NEAR(geodeticToLocalEnu(0, -179.9995, 0, 0, 179.9995, 0)[0], 111.32, 0.05);  // across the antimeridian
}
