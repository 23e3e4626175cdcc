// ~set_reference's core: the mode names, the checks (each refusal its reason), the
// configuration a request gives, and that the estimator re-referenced with it puts the
// same pressure at the requested altitude.
#include "baro_altitude/altitude_estimator.h"
#include "baro_altitude/reference_request.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace baro_altitude;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool says(const char* why, const char* what) { return why != nullptr && std::strstr(why, what) != nullptr; }

/// The fused altitude after `seconds` of a constant pressure at 20 Hz from t0_us.
double altitudeAfter(AltitudeEstimator<double>& e, int64_t t0_us, double seconds, double p_pa) {
  for (int64_t t = t0_us; t <= t0_us + static_cast<int64_t>(seconds * 1e6); t += 50000) e.addPressure(t, p_pa);
  return e.solution().altitude_msl_m;
}
}  // namespace

TEST(ReferenceRequest, ModeNames) {
  ReferenceMode m = ReferenceMode::kGps;
  EXPECT_TRUE(parseReferenceMode("known_altitude", m));
  EXPECT_EQ(m, ReferenceMode::kKnownAltitude);
  EXPECT_TRUE(parseReferenceMode("qnh", m));
  EXPECT_EQ(m, ReferenceMode::kQnh);
  EXPECT_TRUE(parseReferenceMode("gps", m));
  EXPECT_EQ(m, ReferenceMode::kGps);
  EXPECT_FALSE(parseReferenceMode("gp", m));
  EXPECT_FALSE(parseReferenceMode("gpss", m));
  EXPECT_FALSE(parseReferenceMode("", m));
  EXPECT_FALSE(parseReferenceMode("QNH", m));
}

TEST(ReferenceRequest, Checks) {
  EXPECT_EQ(checkReferenceRequest(ReferenceMode::kKnownAltitude, 260.0, false, false), nullptr);
  EXPECT_EQ(checkReferenceRequest(ReferenceMode::kKnownAltitude, -400.0, false, false), nullptr);
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kKnownAltitude, kNaN, true, true), "NaN"));
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kKnownAltitude, 9500.0, true, true), "outside"));
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kKnownAltitude, -600.0, true, true), "outside"));
  EXPECT_EQ(checkReferenceRequest(ReferenceMode::kQnh, 101325.0, false, false), nullptr);
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kQnh, 1013.0, true, true), "not hPa"));
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kQnh, 120000.0, true, true), "outside"));
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kQnh, -kNaN, true, true), "NaN"));
  EXPECT_EQ(checkReferenceRequest(ReferenceMode::kGps, kNaN, true, true), nullptr);  // value unused
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kGps, 0.0, false, true), "no GPS fix"));
  EXPECT_TRUE(says(checkReferenceRequest(ReferenceMode::kGps, 0.0, true, false), "vertical sigma"));
}

TEST(ReferenceRequest, EstimatorReReferenced) {
  AltitudeEstimatorConfig<double> c;
  c.reference.reference_altitude_m = 300.0;
  c.reference.averaging_time_s = 1.0;
  AltitudeEstimator<double> e(c);
  const double p = 97000.0;
  EXPECT_NEAR(altitudeAfter(e, 0, 3.0, p), 300.0, 0.05);
  // A known altitude: the same pressure is there now.
  c.reference = withReference(c.reference, ReferenceMode::kKnownAltitude, 455.0);
  e.setConfig(c);
  e.reset();
  EXPECT_NEAR(altitudeAfter(e, 4000000, 3.0, p), 455.0, 0.05);
  // A QNH: the ISA altitude of the pressure against it (the known altitude is kept).
  c.reference = withReference(c.reference, ReferenceMode::kQnh, 101325.0);
  EXPECT_DOUBLE_EQ(c.reference.reference_altitude_m, 455.0);
  e.setConfig(c);
  e.reset();
  EXPECT_NEAR(altitudeAfter(e, 8000000, 3.0, p), isa::altitudeFromQnh(p, 101325.0), 0.05);
  EXPECT_NEAR(isa::altitudeFromQnh(p, 101325.0), 366.4, 0.1);  // 44330.8 m (1 - (p / QNH)^0.190263)
}
