// Unit tests of the altitude core: ISA formula, input rejection, sources, resets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "baro_altitude/altitude_estimator.h"
#include "baro_altitude/vertical_acceleration.h"

using namespace baro_altitude;

TEST(IsaAtmosphere, StandardValues) {
  // ISA table: 1000 m -> 89874.6 Pa, 5000 m -> 54019.9 Pa (ISO 2533).
  EXPECT_NEAR(isa::altitudeFromQnh(101325.0, 101325.0), 0.0, 1e-9);
  EXPECT_NEAR(isa::altitudeFromQnh(89874.6, 101325.0), 1000.0, 0.2);
  EXPECT_NEAR(isa::altitudeFromQnh(54019.9, 101325.0), 5000.0, 0.5);
  EXPECT_NEAR(isa::kExponent, 0.190263, 1e-6);
  for (double h : {-300.0, 0.0, 250.0, 1234.5, 8000.0}) {
    const double p = isa::pressureFromAltitude(h, 100000.0, 100.0, 285.0);
    EXPECT_NEAR(isa::altitudeFromPressure(p, 100000.0, 100.0, 285.0), h, 1e-6);
  }
}

TEST(IsaAtmosphere, WarmAirStretchesHeights) {
  const double p = isa::pressureFromAltitude(100.0, 100000.0, 0.0, 288.15);
  const double warm = isa::altitudeFromPressure(p, 100000.0, 0.0, 288.15 + 10.0);
  EXPECT_NEAR(warm / 100.0, (288.15 + 10.0) / 288.15, 1e-3);
}

TEST(IsaAtmosphere, TemperatureCompensation) {
  EXPECT_DOUBLE_EQ(isa::compensatePressure(100000.0, 35.0, -2.0, 25.0), 100020.0);
  EXPECT_DOUBLE_EQ(isa::compensatePressure(100000.0, 35.0, 0.0, 25.0), 100000.0);
}

TEST(InputCheck, BadInputsRejectedWithReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(checkPressure(nan), InputError::kNotFinite);
  EXPECT_EQ(checkPressure(inf), InputError::kNotFinite);
  EXPECT_EQ(checkPressure(0.0), InputError::kPressureNotPositive);
  EXPECT_EQ(checkPressure(-5.0), InputError::kPressureNotPositive);
  EXPECT_EQ(checkPressure(500.0), InputError::kPressureOutOfRange);
  EXPECT_EQ(checkPressure(2e5), InputError::kPressureOutOfRange);
  EXPECT_EQ(checkPressure(101325.0), InputError::kNone);
  EXPECT_EQ(checkTemperature(-61.0), InputError::kTemperatureOutOfRange);
  EXPECT_EQ(checkTemperature(91.0), InputError::kTemperatureOutOfRange);
  EXPECT_EQ(checkTemperature(nan), InputError::kNotFinite);
  EXPECT_EQ(checkTemperature(25.0), InputError::kNone);
  EXPECT_EQ(checkAltitude(25000.0), InputError::kAltitudeOutOfRange);
  EXPECT_EQ(checkAltitude(-2000.0), InputError::kAltitudeOutOfRange);
  EXPECT_EQ(checkAcceleration(200.0f), InputError::kAccelerationOutOfRange);
  EXPECT_STREQ(describe(InputError::kPressureNotPositive), "pressure is zero or negative");
  for (int e = 0; e <= static_cast<int>(InputError::kNotReady); ++e)
    EXPECT_STRNE(describe(static_cast<InputError>(e)), "unknown error");
}

namespace {
constexpr int64_t kUs = 1000000;

AltitudeEstimatorConfig<double> quickConfig() {
  AltitudeEstimatorConfig<double> c;
  c.reference.averaging_time_s = 1.0;
  c.reference.reference_altitude_m = 100.0;
  return c;
}

// 2 s of a constant pressure at 20 Hz: the reference is set and the filter runs.
void feedBaro(AltitudeEstimator<double>& est, int64_t from_us, int64_t to_us, double p = 100000.0) {
  for (int64_t t = from_us; t <= to_us; t += 50000) ASSERT_EQ(est.addPressure(t, p), InputError::kNone);
}
}  // namespace

TEST(AltitudeEstimator, BadInputsNeverReachTheOutput) {
  AltitudeEstimator<double> est(quickConfig());
  feedBaro(est, 0, 2 * kUs);
  const auto before = est.solution();
  ASSERT_TRUE(before.valid);
  EXPECT_NEAR(before.altitude_msl_m, 100.0, 1e-6);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int64_t t = 2 * kUs + 10000;
  EXPECT_EQ(est.addPressure(t, nan), InputError::kNotFinite);
  EXPECT_EQ(est.addPressure(t, 0.0), InputError::kPressureNotPositive);
  EXPECT_EQ(est.addPressure(t, -100.0), InputError::kPressureNotPositive);
  EXPECT_EQ(est.addTemperature(t, 150.0), InputError::kTemperatureOutOfRange);
  EXPECT_EQ(est.addTemperature(t, -80.0), InputError::kTemperatureOutOfRange);
  EXPECT_EQ(est.addGps(t, nan, 4.0, 1.0), InputError::kNotFinite);
  EXPECT_EQ(est.addGps(t, 1e6, 4.0, 1.0), InputError::kAltitudeOutOfRange);
  EXPECT_EQ(est.addGps(t, 100.0, nan, 1.0), InputError::kVarianceInvalid);
  // A pressure whose altitude is absurd (about 25 km above the reference).
  EXPECT_EQ(est.addPressure(t, 2500.0), InputError::kAltitudeOutOfRange);
  const auto after = est.solution();
  EXPECT_DOUBLE_EQ(after.altitude_msl_m, before.altitude_msl_m);
  EXPECT_TRUE(std::isfinite(after.altitude_msl_variance_m2));
  // Same-stamp and backwards stamps.
  EXPECT_EQ(est.addPressure(2 * kUs, 100000.0), InputError::kTimeNotMonotonic);
  EXPECT_EQ(est.addPressure(0, 100000.0), InputError::kTimeJumpedBack);
}

TEST(AltitudeEstimator, BarometerOnlyIsRelativeToStart) {
  auto c = quickConfig();
  c.reference.reference_altitude_m = 0.0;
  AltitudeEstimator<double> est(c);
  feedBaro(est, 0, 2 * kUs);
  EXPECT_EQ(est.solution().source, Source::kBaroOnly);
  // Climb 10 m (ISA pressure at 10 m above the start level).
  const double p10 = isa::pressureFromAltitude(10.0, 100000.0, 0.0, isa::standardTemperatureK(0.0));
  feedBaro(est, 2 * kUs + 50000, 12 * kUs, p10);
  EXPECT_NEAR(est.solution().altitude_relative_m, 10.0, 0.05);
  EXPECT_NEAR(est.baroSolution().altitude_relative_m, 10.0, 0.05);
}

TEST(AltitudeEstimator, GpsOnlyWithoutBarometer) {
  AltitudeEstimator<double> est(quickConfig());
  for (int i = 0; i <= 20; ++i)
    ASSERT_EQ(est.addGps(i * 200000, 321.0, 9.0, 1.0), InputError::kNone);
  const auto s = est.solution();
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.source, Source::kGpsOnly);
  EXPECT_NEAR(s.altitude_msl_m, 321.0, 1e-6);
  EXPECT_FALSE(est.baroSolution().valid);
}

TEST(AltitudeEstimator, SourceFollowsTheSensors) {
  AltitudeEstimator<double> est(quickConfig());
  int64_t t = 0;
  for (; t <= 5 * kUs; t += 50000) {
    est.addPressure(t, 100000.0);
    if (t % 200000 == 0) est.addGps(t, 100.0, 9.0, 1.0);
  }
  EXPECT_EQ(est.solution().source, Source::kBlend);
  for (; t <= 10 * kUs; t += 50000) est.addPressure(t, 100000.0);  // GPS lost
  EXPECT_EQ(est.solution().source, Source::kBaroOnly);
  for (; t <= 15 * kUs; t += 200000) est.addGps(t, 100.0, 9.0, 1.0);  // barometer lost
  EXPECT_EQ(est.solution().source, Source::kGpsOnly);
  EXPECT_TRUE(est.solution().valid);
}

TEST(AltitudeEstimator, GpsReferenceAveragesGoodFixes) {
  auto c = quickConfig();
  c.reference.mode = ReferenceMode::kGps;
  c.reference.gps_reference_time_s = 3.0;
  AltitudeEstimator<double> est(c);
  int64_t t = 0;
  for (; t <= 6 * kUs; t += 50000) {
    est.addPressure(t, 100000.0);
    // Alternating +-2 m around 432 m; a bad fix (sigma 50 m) is not averaged.
    if (t % 200000 == 0) est.addGps(t, 432.0 + ((t / 200000) % 2 ? 2.0 : -2.0), 4.0, 1.0);
    if (t == 1400000) est.addGps(t + 1, 900.0, 2500.0, 9.0);
  }
  ASSERT_TRUE(est.reference().altitudeReady());
  EXPECT_NEAR(est.reference().referenceAltitudeM(), 432.0, 0.5);
  EXPECT_NEAR(est.solution().altitude_msl_m, 432.0, 0.5);
  EXPECT_NEAR(est.baroSolution().altitude_msl_m, 432.0, 0.5);
  EXPECT_NEAR(est.solution().altitude_relative_m, 0.0, 0.2);
}

TEST(AltitudeEstimator, GpsReferenceModeOutputsBeforeTheFixesAreAveraged) {
  auto c = quickConfig();  // provisional reference: 100 m
  c.reference.mode = ReferenceMode::kGps;
  c.reference.gps_reference_time_s = 3.0;
  AltitudeEstimator<double> est(c);
  int64_t t = 0;
  for (; t <= 2 * kUs; t += 50000) ASSERT_EQ(est.addPressure(t, 100000.0), InputError::kNone);
  // No GPS yet: barometer only, relative to start, on the provisional altitude.
  ASSERT_TRUE(est.solution().valid);
  EXPECT_EQ(est.solution().source, Source::kBaroOnly);
  EXPECT_NEAR(est.solution().altitude_msl_m, 100.0, 1e-6);
  // While the fixes are being averaged they do not enter the blend.
  for (; t <= 4 * kUs; t += 50000) {
    est.addPressure(t, 100000.0);
    if (t % 200000 == 0) est.addGps(t, 432.0, 4.0, 1.0);
  }
  EXPECT_FALSE(est.reference().altitudeReady());
  EXPECT_EQ(est.solution().source, Source::kBaroOnly);
  EXPECT_EQ(est.solution().gps_rejected_count, 0u);
  // The provisional level is a guess and says so: the coming 332 m step lies inside 3
  // sigma of both outputs; the barometer's own precision is in the relative altitude.
  EXPECT_TRUE(est.referenceProvisional());
  const auto before = est.solution();
  EXPECT_GT(3.0 * std::sqrt(before.altitude_msl_variance_m2), 332.0);
  EXPECT_GT(3.0 * std::sqrt(est.baroSolution().altitude_msl_variance_m2), 332.0);
  for (; t <= 8 * kUs; t += 50000) {
    est.addPressure(t, 100000.0);
    if (t % 200000 == 0) est.addGps(t, 432.0, 4.0, 1.0);
  }
  ASSERT_TRUE(est.reference().altitudeReady());
  EXPECT_FALSE(est.referenceProvisional());
  EXPECT_LT(est.solution().altitude_msl_variance_m2, 4.0);  // the GPS level is known now
  EXPECT_LT(est.baroSolution().altitude_msl_variance_m2, 4.0);
  EXPECT_EQ(est.solution().source, Source::kBlend);
  EXPECT_NEAR(est.solution().altitude_msl_m, 432.0, 0.1);
  EXPECT_NEAR(est.solution().altitude_relative_m, 0.0, 0.1);
  EXPECT_EQ(est.solution().gps_rejected_count, 0u);
}

TEST(AltitudeEstimator, QnhReference) {
  auto c = quickConfig();
  c.reference.mode = ReferenceMode::kQnh;
  c.reference.qnh_pa = 102000.0;
  AltitudeEstimator<double> est(c);
  const double p = isa::pressureFromAltitude(300.0, 102000.0, 0.0, isa::kSeaLevelTemperatureK);
  feedBaro(est, 0, 2 * kUs, p);
  EXPECT_NEAR(est.solution().altitude_msl_m, 300.0, 0.01);
  EXPECT_NEAR(est.solution().altitude_relative_m, 0.0, 0.01);
}

TEST(AltitudeEstimator, LateFixDuringClimbIsComparedWithTheAltitudeOfItsStamp) {
  // Steady 2 m/s climb, exact barometer and GPS; every fix arrives 0.5 s after its
  // stamp. Compared with the current altitude it would read 1 m low and push the
  // bias to +1 m; compared at its own time it agrees.
  auto c = quickConfig();
  c.reference.reference_altitude_m = 0.0;
  c.gps_min_stddev_m = 0.1;
  AltitudeEstimator<double> est(c);
  const double t_ref_k = isa::standardTemperatureK(0.0);
  auto altitude_at = [](int64_t t_us) { return t_us < 2 * kUs ? 0.0 : 2.0 * (t_us - 2 * kUs) * 1e-6; };
  for (int64_t t = 0; t <= 120 * kUs; t += 50000) {
    ASSERT_EQ(est.addPressure(t, isa::pressureFromAltitude(altitude_at(t), 100000.0, 0.0, t_ref_k)),
              InputError::kNone);
    const int64_t stamp = t - 500000;
    if (stamp >= 0 && stamp % 200000 == 0) {
      ASSERT_EQ(est.addGps(stamp, altitude_at(stamp), 0.01, 1.0), InputError::kNone);
    }
  }
  const auto s = est.solution();
  EXPECT_EQ(s.source, Source::kBlend);
  EXPECT_NEAR(s.baro_bias_m, 0.0, 0.1);
  EXPECT_NEAR(s.altitude_msl_m, altitude_at(120 * kUs), 0.1);
  EXPECT_NEAR(s.vertical_speed_mps, 2.0, 0.05);
}

TEST(AltitudeEstimator, FixStampedAheadOfTheBarometerLeavesNoOffset) {
  // The opposite interleaving: each fix carries a stamp 0.8 s after the pressure it
  // arrives with (seen on the virtual board), so the state runs ahead of the next
  // pressure samples; those are compared at their own time, none is dropped.
  auto c = quickConfig();
  c.reference.reference_altitude_m = 0.0;
  c.gps_min_stddev_m = 0.1;
  AltitudeEstimator<double> est(c);
  const double t_ref_k = isa::standardTemperatureK(0.0);
  auto altitude_at = [](int64_t t_us) { return t_us < 2 * kUs ? 0.0 : 2.0 * (t_us - 2 * kUs) * 1e-6; };
  for (int64_t t = 0; t <= 120 * kUs; t += 50000) {
    ASSERT_EQ(est.addPressure(t, isa::pressureFromAltitude(altitude_at(t), 100000.0, 0.0, t_ref_k)),
              InputError::kNone) << "at t = " << t;
    if (t % 1000000 == 0) {
      const int64_t stamp = t + 800000;
      ASSERT_EQ(est.addGps(stamp, altitude_at(stamp), 0.01, 1.0), InputError::kNone);
    }
  }
  const auto s = est.solution();
  EXPECT_EQ(s.source, Source::kBlend);
  EXPECT_NEAR(s.baro_bias_m, 0.0, 0.1);
  EXPECT_NEAR(s.altitude_msl_m - 2.0 * (s.stamp_us - 2 * kUs) * 1e-6, 0.0, 0.1);
  EXPECT_NEAR(s.vertical_speed_mps, 2.0, 0.05);
}

// Opening the bias must not forget what the barometer said: it measures h + b, so
// the opened uncertainty is in how that sum splits. Opening P_bb alone (the bug
// behind "fused 0.17 m worse than barometer-only 0.10 m" on the virtual board)
// gave the next barometer sample a gain of ~1 on the bias: the bias became that
// one sample's noise and stayed, the GPS being far too weak to move it back.
TEST(KalmanAltitude, OpeningTheBiasKeepsTheBarometerSum) {
  KalmanAltitudeConfig<double> c;
  c.baro_stddev_m = 0.3;
  KalmanAltitude<double> kf(c);
  kf.initialize(100.0, 0.09);
  for (int i = 0; i < 60; ++i) {
    kf.predict(1.0 / 30.0, 0.0, false);
    kf.updateBaro(100.0);
  }
  auto sumVariance = [&kf]() {
    return kf.variance(0) + kf.variance(2) + 2.0 * kf.covariance(0, 2);
  };
  const double sum_before = sumVariance();
  const double bias_before = kf.baroBias();
  kf.openBias(10.0, 0.003);
  EXPECT_NEAR(sumVariance(), sum_before, 1e-12);  // h + b as well known as before
  EXPECT_GT(kf.variance(2), 99.0);                // the split is open
  EXPECT_GT(kf.variance(0), 99.0);
  // One barometer sample 0.3 m high (one sigma of noise) hardly moves the bias:
  // it is evidence about h + b, not about b.
  kf.predict(1.0 / 30.0, 0.0, false);
  kf.updateBaro(100.3);
  EXPECT_LT(std::fabs(kf.baroBias() - bias_before), 0.01);
  EXPECT_GT(kf.variance(2), 99.0);
  // The GPS, the only source of the split, moves the level and the bias together.
  const double sum_m = kf.altitude() + kf.baroBias();
  EXPECT_NEAR(sum_m, 100.0, 0.1);
  kf.updateGps(102.0, 4.0);
  EXPECT_NEAR(kf.altitude() + kf.baroBias(), sum_m, 0.01);
  EXPECT_NEAR(kf.altitude(), 102.0, 0.1);
}

// The level opened when the GPS joins follows the reference mode: with a known start
// altitude (and with the GPS reference, which is the receiver's own mean) the GPS
// corrects the drift only, the first fixes do not move the altitude; with QNH
// (another place's pressure, rounded) the GPS takes the level.
TEST(AltitudeEstimator, GpsJoiningMovesTheLevelOnlyWithQnh) {
  for (ReferenceMode mode : {ReferenceMode::kKnownAltitude, ReferenceMode::kQnh}) {
    auto c = quickConfig();
    c.reference.mode = mode;
    AltitudeEstimator<double> est(c);
    int64_t t = 0;
    for (; t <= 3 * kUs; t += 50000) est.addPressure(t, 100000.0);
    const double level = est.solution().altitude_msl_m;
    // 10 s of fixes 5 m above the barometer's level.
    for (; t <= 13 * kUs; t += 50000) {
      est.addPressure(t, 100000.0);
      if (t % 1000000 == 0) est.addGps(t, level + 5.0, 25.0, 1.0);
    }
    const auto s = est.solution();
    ASSERT_EQ(s.source, Source::kBlend);
    if (mode == ReferenceMode::kQnh) {
      EXPECT_GT(s.altitude_msl_m - level, 3.0);
      EXPECT_NEAR(s.altitude_msl_m + s.baro_bias_m, level, 0.05);  // the barometer's sum kept
    } else {
      EXPECT_LT(std::fabs(s.altitude_msl_m - level), 0.1);
      EXPECT_LT(std::fabs(s.baro_bias_m), 0.1);
    }
  }
}

// The GPS's correlated error g (gps_error_tau_s, gps_error_correlated_fraction):
// 300 fixes a second apart, all 5 m above a start altitude known to 10 m, with a
// reported sigma of 5 m. Taken as white they pin the altitude to 5/sqrt(300) =
// 0.3 m; with half the variance correlated over 120 s they are worth a few
// independent fixes, and what the fixes agree on is h + g, not h alone.
TEST(KalmanAltitude, CorrelatedGpsErrorIsNotAveragedAway) {
  KalmanAltitudeConfig<double> white;
  white.accel_noise_density = 1e-3;  // a nearly constant altitude: only the GPS's averaging counts
  KalmanAltitudeConfig<double> gm = white;
  gm.gps_error_tau_s = 120.0;
  gm.gps_error_correlated_fraction = 0.5;
  KalmanAltitude<double> w(white), g(gm);
  w.initialize(100.0, 100.0);
  g.initialize(100.0, 100.0);
  for (int k = 0; k < 300; ++k) {
    w.predict(1.0, 0.0, false);
    g.predict(1.0, 0.0, false);
    ASSERT_EQ(w.updateGps(105.0, 25.0), GpsUpdateResult::kAccepted);
    ASSERT_EQ(g.updateGps(105.0, 25.0), GpsUpdateResult::kAccepted);
  }
  const double sw = std::sqrt(w.variance(KalmanAltitude<double>::kH));
  const double sg = std::sqrt(g.variance(KalmanAltitude<double>::kH));
  std::printf("300 fixes: altitude sigma %.3f m white, %.3f m with g\n", sw, sg);
  EXPECT_LT(sw, 0.8);
  EXPECT_GT(sg, 2.0 * sw);
  EXPECT_DOUBLE_EQ(w.gpsError(), 0.0);
  EXPECT_NEAR(g.altitude() + g.gpsError(), 105.0, 0.3);  // the fixes' level is h + g
  // The variance stays below the stationary 12.5 m^2 it started from.
  EXPECT_LT(g.variance(KalmanAltitude<double>::kG), 12.5);
  // A few fixes split their 5 m between h (prior 100 m^2) and g (12.5 m^2).
  KalmanAltitude<double> g2(gm);
  g2.initialize(100.0, 100.0);
  for (int k = 0; k < 5; ++k) {
    g2.predict(1.0, 0.0, false);
    g2.updateGps(105.0, 25.0);
  }
  const double g0 = g2.gpsError();
  EXPECT_GT(g0, 0.2);
  EXPECT_GT(g2.altitude() - 100.0, 2.0 * g0);
  // Without fixes g decays with its time constant, and its variance returns to
  // the stationary value.
  for (int k = 0; k < 120; ++k) g2.predict(1.0, 0.0, false);
  EXPECT_NEAR(g2.gpsError(), g0 * std::exp(-1.0), 1e-9);
  for (int k = 0; k < 1200; ++k) g.predict(1.0, 0.0, false);
  EXPECT_NEAR(g.variance(KalmanAltitude<double>::kG), 12.5, 0.01);
  // A fix reporting a worse accuracy (VDOP up) raises g's variance at once.
  const double before = g.variance(KalmanAltitude<double>::kG);
  g.updateGps(g.altitude() + g.gpsError(), 100.0);
  g.predict(1e-6, 0.0, false);
  EXPECT_GT(g.variance(KalmanAltitude<double>::kG), before + 20.0);
}

TEST(VerticalAcceleration, RotatesSpecificForceIntoEnuUp) {
  const double g = 9.80665;
  double a = 99.0;
  // Level, at rest: +g on body z.
  ASSERT_TRUE(verticalAccelerationEnu(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, g, g, a));
  EXPECT_NEAR(a, 0.0, 1e-12);
  // Level, climbing with 2 m/s^2: 11.8 on body z.
  ASSERT_TRUE(verticalAccelerationEnu(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, g + 2.0, g, a));
  EXPECT_NEAR(a, 2.0, 1e-12);
  // Rolled 90 deg right wing down (+90 deg about x in FLU): body y (left) points up.
  const double h = std::sqrt(0.5);
  ASSERT_TRUE(verticalAccelerationEnu(h, h, 0.0, 0.0, 0.0, g, 0.0, g, a));
  EXPECT_NEAR(a, 0.0, 1e-9);
  // Pitched 90 deg nose-up (-90 deg about y in FLU): body x points up, +g on it.
  ASSERT_TRUE(verticalAccelerationEnu(h, 0.0, -h, 0.0, g, 0.0, 0.0, g, a));
  EXPECT_NEAR(a, 0.0, 1e-9);
  // An unnormalised quaternion gives the same; a zero or NaN one is refused.
  ASSERT_TRUE(verticalAccelerationEnu(2.0, 0.0, 0.0, 0.0, 0.0, 0.0, g + 1.0, g, a));
  EXPECT_NEAR(a, 1.0, 1e-12);
  a = 5.0;
  EXPECT_FALSE(verticalAccelerationEnu(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, g, g, a));
  EXPECT_FALSE(verticalAccelerationEnu(std::nan(""), 0.0, 0.0, 0.0, 0.0, 0.0, g, g, a));
  EXPECT_FALSE(verticalAccelerationEnu(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, std::nan(""), g, a));
  EXPECT_EQ(a, 5.0);
}
