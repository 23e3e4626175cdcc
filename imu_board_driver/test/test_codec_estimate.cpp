// The board's cooked fields: groups taken whole, in range, in REP 103 units and axes.
#include <cmath>

#include <gtest/gtest.h>

#include "imu_board_driver/board_estimate.h"

using namespace imu_board;

namespace {

struct Extracted {
  BoardEstimate est;
  EstimateDrops drops;
};

Extracted extract(const char* payload) {
  DataFields f;
  parseDataFields(payload, f, nullptr);
  Extracted e;
  extractBoardEstimate(f, EstimateLimits{}, e.est, e.drops);
  return e;
}

uint64_t dropped(const Extracted& e, EstimatePart p, EstimateDrop d) {
  return e.drops.count[static_cast<int>(p)][static_cast<int>(d)];
}

}  // namespace

TEST(BoardEstimate, R3AnswerInRadians) {
  const Extracted e = extract("ts:1000,n:3,x:10,y:-20,z:3141,x_c:524,y_c:-100,z_c:-1571,altP:212.5,");
  ASSERT_TRUE(e.est.has(EstimatePart::kEuler));
  ASSERT_TRUE(e.est.has(EstimatePart::kEulerRaw));
  ASSERT_TRUE(e.est.has(EstimatePart::kBaroAltitude));
  EXPECT_FALSE(e.est.has(EstimatePart::kQuaternion));
  EXPECT_FALSE(e.est.has(EstimatePart::kFix));
  EXPECT_DOUBLE_EQ(e.est.euler_rad[0], 0.524);
  EXPECT_DOUBLE_EQ(e.est.euler_rad[1], -0.100);
  EXPECT_DOUBLE_EQ(e.est.euler_rad[2], -1.571);
  EXPECT_DOUBLE_EQ(e.est.euler_raw_rad[2], 3.141);
  EXPECT_DOUBLE_EQ(e.est.baro_altitude_m, 212.5);
  EXPECT_EQ(e.drops.total(), 0u);
}

TEST(BoardEstimate, QuaternionNormalisedOrRefused) {
  Extracted e = extract("q1:0.5,q2:0.5,q3:0.5,q4:0.52,");
  ASSERT_TRUE(e.est.has(EstimatePart::kQuaternion));
  const double* q = e.est.q_wxyz;
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
  EXPECT_NEAR(q[3] / q[0], 1.04, 1e-12);

  e = extract("q1:0,q2:0,q3:0,q4:0,");
  EXPECT_FALSE(e.est.has(EstimatePart::kQuaternion));
  EXPECT_EQ(dropped(e, EstimatePart::kQuaternion, EstimateDrop::kOutOfRange), 1u);

  e = extract("q1:1,q2:0,q4:0,");
  EXPECT_FALSE(e.est.has(EstimatePart::kQuaternion));
  EXPECT_EQ(dropped(e, EstimatePart::kQuaternion, EstimateDrop::kIncomplete), 1u);
}

TEST(BoardEstimate, AnglesOutOfRangeAreRefused) {
  // Pitch beyond +-pi/2, roll beyond +-pi; a mrad of rounding past pi is accepted.
  Extracted e = extract("x_c:0,y_c:1600,z_c:0,");
  EXPECT_FALSE(e.est.has(EstimatePart::kEuler));
  EXPECT_EQ(dropped(e, EstimatePart::kEuler, EstimateDrop::kOutOfRange), 1u);
  e = extract("x:-3200,y:0,z:0,");
  EXPECT_EQ(dropped(e, EstimatePart::kEulerRaw, EstimateDrop::kOutOfRange), 1u);
  e = extract("x_c:3142,y_c:1571,z_c:-3142,");
  EXPECT_TRUE(e.est.has(EstimatePart::kEuler));
}

TEST(BoardEstimate, NanOrMissingFieldMakesTheGroupIncomplete) {
  // The parser drops a non-finite value; the group then lacks a field.
  const Extracted e = extract("vx:1.5,vy:nan,vz:0.1,latG:50.06,lonG:19.94,");
  EXPECT_FALSE(e.est.has(EstimatePart::kVelocity));
  EXPECT_FALSE(e.est.has(EstimatePart::kFix));
  EXPECT_EQ(dropped(e, EstimatePart::kVelocity, EstimateDrop::kIncomplete), 1u);
  EXPECT_EQ(dropped(e, EstimatePart::kFix, EstimateDrop::kIncomplete), 1u);
  EXPECT_EQ(e.drops.total(), 2u);
}

TEST(BoardEstimate, FixAndHdop) {
  Extracted e = extract("latG:50.0647,lonG:-19.945,altG:219.4,hdop:121,");
  ASSERT_TRUE(e.est.has(EstimatePart::kFix));
  ASSERT_TRUE(e.est.has(EstimatePart::kHdop));
  EXPECT_DOUBLE_EQ(e.est.lat_deg, 50.0647);
  EXPECT_DOUBLE_EQ(e.est.lon_deg, -19.945);
  EXPECT_DOUBLE_EQ(e.est.alt_msl_m, 219.4);
  EXPECT_DOUBLE_EQ(e.est.hdop, 1.21);

  e = extract("latG:95,lonG:19,altG:200,hdop:0,");
  EXPECT_FALSE(e.est.has(EstimatePart::kFix));
  EXPECT_FALSE(e.est.has(EstimatePart::kHdop));
  EXPECT_EQ(dropped(e, EstimatePart::kFix, EstimateDrop::kOutOfRange), 1u);
  EXPECT_EQ(dropped(e, EstimatePart::kHdop, EstimateDrop::kOutOfRange), 1u);

  e = extract("latG:0,lonG:0,altG:0,");  // a board without a fix
  EXPECT_FALSE(e.est.has(EstimatePart::kFix));
  EXPECT_EQ(dropped(e, EstimatePart::kFix, EstimateDrop::kOutOfRange), 1u);
}

TEST(BoardEstimate, WorldVectorsTurnedIntoEnu) {
  // Board world: X north, Y east, Z up.
  const Extracted e = extract("px:10,py:20,pz:30,vx:1,vy:2,vz:-3,dx:0.1,dy:0.2,dz:0.3,");
  ASSERT_TRUE(e.est.has(EstimatePart::kPosition));
  ASSERT_TRUE(e.est.has(EstimatePart::kVelocity));
  ASSERT_TRUE(e.est.has(EstimatePart::kIncrement));
  EXPECT_DOUBLE_EQ(e.est.position_enu_m[0], 20);  // east
  EXPECT_DOUBLE_EQ(e.est.position_enu_m[1], 10);  // north
  EXPECT_DOUBLE_EQ(e.est.position_enu_m[2], 30);
  EXPECT_DOUBLE_EQ(e.est.velocity_enu_mps[0], 2);
  EXPECT_DOUBLE_EQ(e.est.velocity_enu_mps[1], 1);
  EXPECT_DOUBLE_EQ(e.est.velocity_enu_mps[2], -3);
  EXPECT_DOUBLE_EQ(e.est.increment_enu_m[0], 0.2);

  const Extracted bad = extract("vx:1,vy:2000,vz:0,altP:-5000,");
  EXPECT_FALSE(bad.est.has(EstimatePart::kVelocity));
  EXPECT_FALSE(bad.est.has(EstimatePart::kBaroAltitude));
  EXPECT_EQ(dropped(bad, EstimatePart::kVelocity, EstimateDrop::kOutOfRange), 1u);
  EXPECT_EQ(dropped(bad, EstimatePart::kBaroAltitude, EstimateDrop::kOutOfRange), 1u);
}

TEST(BoardEstimate, RawFramesCarryNoEstimate) {
  const Extracted e = extract("ts:1,n:1,ax:0,ay:0,az:256,gx:0,gy:0,gz:0,p:101325,t:200,");
  EXPECT_EQ(e.est.valid, 0u);
  EXPECT_EQ(e.drops.total(), 0u);
}

TEST(BoardEstimate, EulerAndQuaternionAreInverse) {
  const double rpy[3] = {0.3, -0.7, 2.5};
  double q[4], back[3];
  quaternionFromEuler(rpy, q);
  // R = Rz Ry Rx: a body x axis pointing along the yaw and pitch.
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r00 = 1 - 2 * (y * y + z * z), r10 = 2 * (x * y + w * z), r20 = 2 * (x * z - w * y);
  EXPECT_NEAR(r00, std::cos(2.5) * std::cos(-0.7), 1e-12);
  EXPECT_NEAR(r10, std::sin(2.5) * std::cos(-0.7), 1e-12);
  EXPECT_NEAR(r20, -std::sin(-0.7), 1e-12);
  eulerFromQuaternion(q, back);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], rpy[i], 1e-12);
}

TEST(BoardEstimate, CovarianceFromHdop) {
  double c[9];
  covarianceFromHdop(1.5, 4.0, c);
  EXPECT_DOUBLE_EQ(c[0], 18.0);  // (1.5 * 4)^2 / 2
  EXPECT_DOUBLE_EQ(c[4], 18.0);
  EXPECT_DOUBLE_EQ(c[8], 144.0);  // (2 * 1.5 * 4)^2
  EXPECT_DOUBLE_EQ(c[1], 0.0);
}

TEST(BoardEstimate, GgaGeoidSeparation) {
  double sep = 0;
  ASSERT_TRUE(ggaGeoidSeparation(
      "$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65", sep));
  EXPECT_DOUBLE_EQ(sep, 25.0);
  ASSERT_TRUE(ggaGeoidSeparation("$GNGGA,1,2,N,3,E,1,8,0.9,10.0,M,-31.5,M,,*00", sep));
  EXPECT_DOUBLE_EQ(sep, -31.5);
  EXPECT_FALSE(ggaGeoidSeparation("$GPGGA,085032.00,,,,,0,00,,,M,,M,,*66", sep));
  EXPECT_FALSE(ggaGeoidSeparation("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,0,A*77", sep));
  EXPECT_FALSE(ggaGeoidSeparation("$GPGGA,1,2", sep));
}
