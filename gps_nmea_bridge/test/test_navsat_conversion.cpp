// Fix -> NavSatFix/velocity/time rules, without ROS.
#include <gtest/gtest.h>

#include <cmath>

#include "gps_nmea_bridge/geoid_separation.h"
#include "gps_nmea_bridge/navsat_conversion.h"

using namespace gps_nmea;

namespace {

Fix good_fix() {
  Fix f;
  f.time_s = 8 * 3600 + 50 * 60 + 33.0;
  f.date = Date{2010, 2, 5};
  f.lat_deg = 53.9;
  f.lon_deg = 27.5;
  f.alt_msl_m = 266.9;
  f.geoid_sep_m = 25.0;
  f.quality = 1;
  f.mode = 3;
  f.hdop = 2.0;
  f.vdop = 3.0;
  f.systems = kGps;
  return f;
}

TEST(NavSat, AltitudeIsEllipsoidal) {
  const NavSatResult r = to_navsat(good_fix(), ConversionConfig{}, std::nullopt);
  EXPECT_EQ(r.status, kFix);
  EXPECT_DOUBLE_EQ(r.altitude_m, 291.9);
  EXPECT_FALSE(r.altitude_is_msl);
}

TEST(NavSat, MissingGeoidSeparationUsesFallbackElseMsl) {
  Fix f = good_fix();
  f.geoid_sep_m.reset();
  EXPECT_DOUBLE_EQ(to_navsat(f, ConversionConfig{}, 30.0).altitude_m, 296.9);
  const NavSatResult r = to_navsat(f, ConversionConfig{}, std::nullopt);
  EXPECT_DOUBLE_EQ(r.altitude_m, 266.9);
  EXPECT_TRUE(r.altitude_is_msl);
}

TEST(NavSat, CovarianceFromHdopAndVdopTimesUere) {
  ConversionConfig c;
  c.uere_m = 5.0;
  const NavSatResult r = to_navsat(good_fix(), c, std::nullopt);
  EXPECT_EQ(r.covariance_type, kCovApproximated);
  EXPECT_DOUBLE_EQ(r.covariance[0], 10.0 * 10.0 / 2.0);
  EXPECT_DOUBLE_EQ(r.covariance[4], 10.0 * 10.0 / 2.0);
  EXPECT_DOUBLE_EQ(r.covariance[8], 15.0 * 15.0);  // VDOP, not HDOP
  EXPECT_DOUBLE_EQ(r.covariance[1], 0.0);
}

TEST(NavSat, CovarianceFromGstSigmasIsDiagonalKnownInEnuOrder) {
  Fix f = good_fix();
  f.sigma_lat_m = 0.5;  // north
  f.sigma_lon_m = 0.3;  // east
  f.sigma_alt_m = 0.9;
  const NavSatResult r = to_navsat(f, ConversionConfig{}, std::nullopt);
  EXPECT_EQ(r.covariance_type, kCovDiagonalKnown);
  EXPECT_DOUBLE_EQ(r.covariance[0], 0.09);
  EXPECT_DOUBLE_EQ(r.covariance[4], 0.25);
  EXPECT_DOUBLE_EQ(r.covariance[8], 0.81);
}

TEST(NavSat, NoFixHasNoPositionAndUnknownCovariance) {
  Fix f = good_fix();
  f.quality = 0;
  const NavSatResult r = to_navsat(f, ConversionConfig{}, std::nullopt);
  EXPECT_EQ(r.status, kNoFix);
  EXPECT_TRUE(std::isnan(r.latitude_deg));
  EXPECT_TRUE(std::isnan(r.longitude_deg));
  EXPECT_EQ(r.covariance_type, kCovUnknown);
  Fix g = good_fix();
  g.lat_deg.reset();
  EXPECT_EQ(to_navsat(g, ConversionConfig{}, std::nullopt).status, kNoFix);
  Fix dead_reckoning = good_fix();
  dead_reckoning.quality = 6;
  EXPECT_EQ(nav_status_of(dead_reckoning), kNoFix);
}

TEST(NavSat, StatusAndServiceFromQualityAndSystems) {
  Fix f = good_fix();
  f.quality = 2;
  EXPECT_EQ(nav_status_of(f), kSbasFix);
  f.quality = 4;
  EXPECT_EQ(nav_status_of(f), kGbasFix);
  f.quality.reset();  // RMC-only receiver
  EXPECT_EQ(nav_status_of(f), kFix);
  f.systems = kGps | kGlonass | kGalileo | kBeidou;
  EXPECT_EQ(nav_service_of(f), kServiceGps | kServiceGlonass | kServiceGalileo | kServiceCompass);
  f.systems = 0;
  EXPECT_EQ(nav_service_of(f), kServiceGps);
}

TEST(Velocity, CourseInDegreesFromNorthToEnu) {
  Fix f = good_fix();
  f.speed_mps = 10.0;
  f.course_deg = 90.0;  // due east
  auto v = enu_velocity(f);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->east_mps, 10.0, 1e-12);
  EXPECT_NEAR(v->north_mps, 0.0, 1e-12);
  f.course_deg = 180.0;  // due south
  v = enu_velocity(f);
  EXPECT_NEAR(v->north_mps, -10.0, 1e-12);
  f.course_deg = 315.0;  // north-west
  v = enu_velocity(f);
  EXPECT_NEAR(v->east_mps, -10.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(v->north_mps, 10.0 / std::sqrt(2.0), 1e-12);
  f.course_deg.reset();
  EXPECT_FALSE(enu_velocity(f));
}

TEST(Time, UtcDateAndTimeToUnixSeconds) {
  const Fix f = good_fix();
  // 2010-02-05T08:50:33Z
  EXPECT_DOUBLE_EQ(*unix_time_s(f), 1265359833.0);
  Fix g = f;
  g.date.reset();
  EXPECT_FALSE(unix_time_s(g));
}

}  // namespace

namespace {

TEST(NavSat, DeadReckoningFromRmcModeIsNoFix) {
  Fix f = good_fix();
  f.quality = 6;
  EXPECT_EQ(to_navsat(f, ConversionConfig{}, std::nullopt).status, kNoFix);
}

}  // namespace

TEST(GeoidSeparation, ReceiverFirstThenItsLastThenModelElseNone) {
  int model_calls = 0;
  GeoidSeparationTracker with_model([&](double lat, double lon) -> std::optional<double> {
    ++model_calls;
    return lat + lon;  // any function of the position: says where it was asked
  });
  Fix f = good_fix();
  f.geoid_sep_m.reset();
  // No receiver value yet: the model at the fix.
  GeoidSeparation g = with_model.update(f);
  EXPECT_EQ(g.source, GeoidSource::kModel);
  EXPECT_DOUBLE_EQ(*g.separation_m, 53.9 + 27.5);
  // The receiver's wins over the model...
  f.geoid_sep_m = 25.0;
  g = with_model.update(f);
  EXPECT_EQ(g.source, GeoidSource::kReceiver);
  EXPECT_DOUBLE_EQ(*g.separation_m, 25.0);
  // ...and stays when an epoch lacks it (no flip to the model's value).
  f.geoid_sep_m.reset();
  const int calls_before = model_calls;
  g = with_model.update(f);
  EXPECT_EQ(g.source, GeoidSource::kReceiver);
  EXPECT_DOUBLE_EQ(*g.separation_m, 25.0);
  EXPECT_EQ(model_calls, calls_before);

  // Neither: none, never a made-up zero.
  GeoidSeparationTracker bare;
  Fix h = good_fix();
  h.geoid_sep_m.reset();
  g = bare.update(h);
  EXPECT_EQ(g.source, GeoidSource::kNone);
  EXPECT_FALSE(g.separation_m.has_value());
  EXPECT_STREQ(to_string(g.source), "none");
  // A model without a value at the position (outside its grid) is none too.
  GeoidSeparationTracker empty_model([](double, double) { return std::optional<double>(); });
  EXPECT_EQ(empty_model.update(h).source, GeoidSource::kNone);
  // A non-finite receiver field is not taken.
  h.geoid_sep_m = std::nan("");
  EXPECT_EQ(bare.update(h).source, GeoidSource::kNone);
}

TEST(Motion, BearingsBecomeEnuYaw) {
  // REP 103: yaw counter-clockwise from east.
  EXPECT_NEAR(enu_yaw_rad(0.0), M_PI / 2, 1e-12);     // north
  EXPECT_NEAR(enu_yaw_rad(90.0), 0.0, 1e-12);         // east
  EXPECT_NEAR(enu_yaw_rad(180.0), -M_PI / 2, 1e-12);  // south
  EXPECT_NEAR(enu_yaw_rad(270.0), M_PI, 1e-12);       // west: +pi, not -pi
  EXPECT_NEAR(enu_yaw_rad(350.0), 100.0 * M_PI / 180, 1e-12);
  EXPECT_NEAR(enu_yaw_rad(359.99), 90.01 * M_PI / 180, 1e-12);
  for (double b = 0.0; b < 360.0; b += 7.3) {
    const double y = enu_yaw_rad(b);
    EXPECT_GT(y, -M_PI);
    EXPECT_LE(y, M_PI);
    // The same direction: east = cos(yaw) = sin(bearing).
    EXPECT_NEAR(std::cos(y), std::sin(b * M_PI / 180), 1e-12);
    EXPECT_NEAR(std::sin(y), std::cos(b * M_PI / 180), 1e-12);
  }
}

TEST(Motion, HeadingCourseAndVelocityCovariance) {
  MotionConfig c;
  c.heading_stddev_rad = 0.03;
  c.velocity_stddev_mps = 0.2;
  c.course_min_speed_mps = 2.0;
  Fix f = good_fix();
  EXPECT_FALSE(heading_yaw(f, c));
  f.heading_deg = 30.0;
  const auto h = heading_yaw(f, c);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->yaw_rad, 60.0 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(h->variance_rad2, 0.03 * 0.03);

  // Course: only at or above the speed threshold, variance (sigma_v / speed)^2.
  f.course_deg = 45.0;
  f.speed_mps = 1.9;
  EXPECT_FALSE(course_yaw(f, c));
  f.speed_mps = 4.0;
  const auto k = course_yaw(f, c);
  ASSERT_TRUE(k);
  EXPECT_NEAR(k->yaw_rad, M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(k->variance_rad2, (0.2 / 4.0) * (0.2 / 4.0));
  // Not without a valid fix, not with a threshold of zero at a standstill.
  Fix no_fix = f;
  no_fix.mode = 1;
  no_fix.quality = 0;
  EXPECT_FALSE(course_yaw(no_fix, c));
  c.course_min_speed_mps = 0.0;
  f.speed_mps = 0.0;
  EXPECT_FALSE(course_yaw(f, c));

  const std::array<double, 9> v = velocity_covariance_enu(c);
  EXPECT_DOUBLE_EQ(v[0], 0.04);
  EXPECT_DOUBLE_EQ(v[4], 0.04);
  EXPECT_DOUBLE_EQ(v[8], kUnmeasuredVariance);
  EXPECT_DOUBLE_EQ(v[1] + v[2] + v[3] + v[5] + v[6] + v[7], 0.0);
}
