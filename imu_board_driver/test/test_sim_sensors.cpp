// Sensor models: counts at rest, noise levels, lever arm, magnetometer and barometer,
// the true calibration really inverts the sensor errors, the errors follow the unit and
// the noise the seed (unit 1 is config/virtual_board_calibration.yaml); GPS noise follows HDOP, its
// NMEA sentences have valid checksums and parse back to the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "imu_board_driver/sim/gps_model.h"
#include "imu_board_driver/sim/nmea_writer.h"
#include "imu_board_driver/sim/sensor_models.h"

using namespace imu_board::sim;

namespace {

VehicleState restState() {
  VehicleState s;
  return s;  // level, facing east, still
}

struct Stats {
  double sum = 0, sum2 = 0;
  int n = 0;
  void add(double v) { sum += v; sum2 += v * v; ++n; }
  double mean() const { return sum / n; }
  double stddev() const { return std::sqrt(std::max(0.0, sum2 / n - mean() * mean())); }
};

// "$...*hh": the checksum matches.
bool checksumValid(const std::string& s) {
  size_t star = s.rfind('*');
  if (s.empty() || s[0] != '$' || star == std::string::npos || star + 3 != s.size()) return false;
  unsigned cs = std::strtoul(s.substr(star + 1).c_str(), nullptr, 16);
  return nmeaChecksum(s.data() + 1, star - 1) == cs;
}

std::vector<std::string> fields(const std::string& s) {
  std::vector<std::string> out;
  std::string body = s.substr(1, s.rfind('*') - 1), cur;
  for (char c : body) {
    if (c == ',') { out.push_back(cur); cur.clear(); } else cur += c;
  }
  out.push_back(cur);
  return out;
}

double nmeaDeg(const std::string& v, const std::string& hemi, int deg_digits) {
  double d = std::stod(v.substr(0, deg_digits)) + std::stod(v.substr(deg_digits)) / 60.0;
  return (hemi == "S" || hemi == "W") ? -d : d;
}

// Every drawn error parameter of a unit, flattened (offsets, gains, hard iron, soft iron).
std::vector<double> errorsOf(const TruthCalibration& c) {
  std::vector<double> v;
  for (const Eigen::Vector3d* x : {&c.accel_offset_counts, &c.accel_gain, &c.gyro_offset_counts, &c.gyro_gain,
                                   &c.mag_offset_counts})
    for (int i = 0; i < 3; ++i) v.push_back((*x)[i]);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) v.push_back(c.mag_distortion(i, j));  // symmetric
  return v;
}

// The sensor lines ("  accel: {...}" ...) of a calibration YAML's calibration: block.
std::vector<std::string> calibrationLines(std::istream& in) {
  std::vector<std::string> out;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("calibration:", 0) == 0) { inside = true; continue; }
    if (inside && line.rfind("  ", 0) == 0) out.push_back(line);
    else if (inside && !line.empty() && line[0] != '#') inside = false;
  }
  return out;
}

}  // namespace

TEST(SensorModels, AccelerometerAtRestReadsPlusOneGOnZ) {
  SensorSuite suite(SensorSuiteConfig(), 7, 7);
  const TruthCalibration& cal = suite.truthCalibration();
  SensorTruth tr = suite.truth(restState(), 220.0, 0.0);
  Stats ax, az, gx;
  for (int i = 0; i < 4000; ++i) {
    RawImuCounts c = suite.imu(tr, 1.0 / 400, 400);
    ax.add(c.ax);
    az.add(c.az);
    gx.add(c.gx);
    ASSERT_GE(c.az, 240);
    ASSERT_LE(c.az, 275);
  }
  EXPECT_NEAR(az.mean(), 256.0, 12.0);  // 1 g = 256.4 counts, bias and scale error a few counts
  // the true calibration turns the mean back into g
  EXPECT_NEAR(cal.accel_gain.z() * (az.mean() - cal.accel_offset_counts.z()) * kAccelMps2PerCount,
              kGravityMps2, 0.01);
  EXPECT_NEAR(cal.accel_gain.x() * (ax.mean() - cal.accel_offset_counts.x()) * kAccelMps2PerCount, 0.0, 0.01);
  EXPECT_NEAR(az.stddev(), 4.0 / 3.9, 0.15);                    // 4 mg rms
  EXPECT_NEAR(gx.stddev(), 0.03 * std::sqrt(400.0) * 14.375, 1.0);  // 0.6 deg/s rms at 400 Hz
  EXPECT_NEAR(gx.mean(), cal.gyro_offset_counts.x(), 1.5);       // bias ~ 1 deg/s, walking slowly
  EXPECT_LT(std::fabs(cal.gyro_offset_counts.x()), 14.375 * 1.0 + 1e-9);
}

TEST(SensorModels, LeverArmAddsCentripetalAndTangentialTerms) {
  SensorSuiteConfig c;
  SensorSuite suite(c, 1, 1);
  VehicleState s = restState();
  s.omega_body_radps = Eigen::Vector3d(0, 0, 2.0);
  s.omega_dot_body_radps2 = Eigen::Vector3d(0, 0, 3.0);
  SensorTruth tr = suite.truth(s, 220.0, 0.0);
  const Eigen::Vector3d r(0.005, 0.003, 0.0);
  // w x (w x r) = -|w|^2 r (w perpendicular to r); wdot x r = 3 * (-r.y, r.x, 0)
  EXPECT_NEAR(tr.accel_mps2.x(), -4.0 * r.x() - 3.0 * r.y(), 1e-12);
  EXPECT_NEAR(tr.accel_mps2.y(), -4.0 * r.y() + 3.0 * r.x(), 1e-12);
  EXPECT_NEAR(tr.accel_mps2.z(), kGravityMps2, 1e-12);
}

TEST(SensorModels, SaturatesAtTheDatasheetRanges) {
  SensorSuite suite(SensorSuiteConfig(), 3, 3);
  SensorTruth tr = suite.truth(restState(), 220.0, 0.0);
  tr.accel_mps2 = Eigen::Vector3d(30 * kGravityMps2, -30 * kGravityMps2, 0);
  tr.gyro_radps = Eigen::Vector3d(3000 * M_PI / 180, 0, 0);
  RawImuCounts c = suite.imu(tr, 0.0025, 400);
  EXPECT_EQ(c.ax, 4096);
  EXPECT_EQ(c.ay, -4096);
  EXPECT_EQ(c.gx, 28750);
  tr.mag_tesla = Eigen::Vector3d(5e-4, 0, 0);  // 5 gauss: a magnet next to it
  EXPECT_EQ(suite.mag(tr).mx, -4096);          // HMC5883L overflow code
}

TEST(SensorModels, MagnetometerCalibrationRecoversTheEarthField) {
  SensorSuiteConfig c;
  c.mag.noise_mgauss = 0.0;
  SensorSuite suite(c, 11, 11);
  const TruthCalibration& cal = suite.truthCalibration();
  EXPECT_NEAR(cal.mag_field_enu_tesla.norm(), 50e-6, 1e-12);
  EXPECT_NEAR(std::asin(-cal.mag_field_enu_tesla.z() / cal.mag_field_enu_tesla.norm()) * 180 / M_PI, 66.0, 1e-9);
  double worst = 0.0, raw_spread_min = 1e9, raw_spread_max = 0;
  for (int k = 0; k < 24; ++k) {
    VehicleState s;
    s.q_body_to_enu = Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(0.7 * k, Eigen::Vector3d::UnitX());
    SensorTruth tr = suite.truth(s, 220.0, 0.0);
    RawMagCounts m = suite.mag(tr);
    Eigen::Vector3d raw(m.mx, m.my, m.mz);
    raw_spread_min = std::min(raw_spread_min, raw.norm());
    raw_spread_max = std::max(raw_spread_max, raw.norm());
    Eigen::Vector3d si = cal.mag_soft_iron * (raw - cal.mag_offset_counts) * kMagTeslaPerCount;
    worst = std::max(worst, (si - tr.mag_tesla).norm());
  }
  EXPECT_LT(worst, 1.5 * kMagTeslaPerCount);           // within quantization
  EXPECT_GT(raw_spread_max - raw_spread_min, 20.0);     // uncalibrated it is visibly distorted
}

TEST(SensorModels, BarometerFollowsIsaAndWarmsUp) {
  SensorSuiteConfig c;
  SensorSuite suite(c, 5, 5);
  EXPECT_NEAR(isaAltitudeM(isaPressurePa(1234.5)), 1234.5, 1e-6);
  EXPECT_NEAR(isaPressurePa(0.0), 101325.0, 1e-9);
  Stats p;
  SensorTruth tr0 = suite.truth(restState(), 220.0, 0.0);
  for (int i = 0; i < 2000; ++i) p.add(suite.baro(tr0).p_pa);
  EXPECT_NEAR(p.mean(), isaPressurePa(220.0), 0.5);
  EXPECT_NEAR(p.stddev(), 3.0, 0.4);
  SensorTruth tr1 = suite.truth(restState(), 220.0, 600.0);
  EXPECT_NEAR(tr1.temperature_degc, 25.0, 0.01);
  Stats p1;
  for (int i = 0; i < 2000; ++i) p1.add(suite.baro(tr1).p_pa);
  EXPECT_NEAR(p1.mean() - p.mean(), 3.0 * 5.0, 1.0);  // heating drift: 3 Pa/degC * 5 degC
  EXPECT_NEAR(suite.baro(tr1).t_decidegc, 250, 2);
}

TEST(SensorModels, SameUnitAndSeedSameStream) {
  SensorSuite a(SensorSuiteConfig(), 42, 9), b(SensorSuiteConfig(), 42, 9);
  EXPECT_EQ(errorsOf(a.truthCalibration()), errorsOf(b.truthCalibration()));
  SensorTruth tr = a.truth(restState(), 220.0, 0.0);
  for (int i = 0; i < 100; ++i) {
    RawImuCounts x = a.imu(tr, 0.0025, 400), y = b.imu(tr, 0.0025, 400);
    ASSERT_EQ(x.gx, y.gx);
    ASSERT_EQ(x.az, y.az);
    ASSERT_EQ(a.mag(tr).mx, b.mag(tr).mx);
    ASSERT_EQ(a.baro(tr).p_pa, b.baro(tr).p_pa);
  }
}

// A real board: the errors belong to the unit, the noise to the run.
TEST(SensorModels, SameUnitOtherSeedSameErrorsOtherNoise) {
  SensorSuite a(SensorSuiteConfig(), 4, 42), b(SensorSuiteConfig(), 4, 43);
  const std::vector<double> ea = errorsOf(a.truthCalibration()), eb = errorsOf(b.truthCalibration());
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) EXPECT_EQ(ea[i], eb[i]) << "error parameter " << i;
  SensorTruth tr = a.truth(restState(), 220.0, 0.0);
  Stats gx_diff, az_a, az_b;
  int mag_differs = 0, baro_differs = 0;
  for (int i = 0; i < 4000; ++i) {
    RawImuCounts x = a.imu(tr, 0.0025, 400), y = b.imu(tr, 0.0025, 400);
    gx_diff.add(x.gx - y.gx);
    az_a.add(x.az);
    az_b.add(y.az);
    mag_differs += a.mag(tr).mx != b.mag(tr).mx;
    baro_differs += a.baro(tr).p_pa != b.baro(tr).p_pa;
  }
  // independent gyro noise: sqrt(2) * 8.6 counts rms between the two runs
  EXPECT_GT(gx_diff.stddev(), 8.0);
  EXPECT_GT(mag_differs, 2000);   // 2 mG = 2.2 counts rms each
  EXPECT_GT(baro_differs, 3000);  // 3 Pa rms each
  // but the same bias and scale under it: the means agree within the noise of a mean
  EXPECT_NEAR(az_a.mean(), az_b.mean(), 0.15);
}

TEST(SensorModels, OtherUnitSameSeedOtherErrorsSameNoise) {
  SensorSuite a(SensorSuiteConfig(), 4, 42), c(SensorSuiteConfig(), 5, 42);
  const std::vector<double> ea = errorsOf(a.truthCalibration()), ec = errorsOf(c.truthCalibration());
  ASSERT_EQ(ea.size(), ec.size());
  for (size_t i = 0; i < ea.size(); ++i) EXPECT_NE(ea[i], ec[i]) << "error parameter " << i;
  SensorTruth tr = a.truth(restState(), 220.0, 0.0);
  Stats gx_diff;
  for (int i = 0; i < 4000; ++i) {
    RawImuCounts x = a.imu(tr, 0.0025, 400), y = c.imu(tr, 0.0025, 400);
    gx_diff.add(x.gx - y.gx);
    // the barometer's errors are options, not drawn: the same run, the same readings
    ASSERT_EQ(a.baro(tr).p_pa, c.baro(tr).p_pa);
  }
  // the same noise (and bias walk) on both: only the rounding differs, not 12 counts rms
  EXPECT_LT(gx_diff.stddev(), 1.0);
  // ... on top of the other power-on bias (both walk alike)
  EXPECT_NEAR(gx_diff.mean(), a.truthCalibration().gyro_offset_counts.x() - c.truthCalibration().gyro_offset_counts.x(),
              0.3);
}

// The launch's calibration is unit 1's truth: the model must keep drawing the same errors
// for unit 1 (else regenerate it: virtual_board_capture --print-truth-calibration).
TEST(SensorModels, UnitOneIsTheShippedVirtualBoardCalibration) {
  std::string here = __FILE__;
  const std::string tail = "imu_board_driver/test/test_sim_sensors.cpp";
  ASSERT_GE(here.size(), tail.size());
  ASSERT_EQ(here.substr(here.size() - tail.size()), tail) << here;
  const std::string path = here.substr(0, here.size() - tail.size()) + "config/virtual_board_calibration.yaml";
  std::ifstream f(path);
  ASSERT_TRUE(f.good()) << "cannot read " << path;
  std::vector<std::string> shipped = calibrationLines(f);
  ASSERT_EQ(shipped.size(), 4u) << path;
  for (uint64_t seed : {1u, 3u, 12345u}) {
    std::stringstream yaml;
    SensorSuite(SensorSuiteConfig(), 1, seed).truthCalibration().writeYaml(yaml);
    EXPECT_EQ(calibrationLines(yaml), shipped) << "seed " << seed;
  }
  std::stringstream other;
  SensorSuite(SensorSuiteConfig(), 2, 1).truthCalibration().writeYaml(other);
  EXPECT_NE(calibrationLines(other), shipped);
}

TEST(GpsModel, NoiseFollowsHdopAndOutageHasNoFix) {
  Geodesy geo{GeoConfig()};
  GpsModelConfig c;
  c.outage_start_s = 100.0;
  c.outage_duration_s = 10.0;
  GpsModel gps(c, geo, 9, 3000.0);
  VehicleState s;
  s.position_enu_m = Eigen::Vector3d(100, -50, 30);
  double sum_h2 = 0, sum_v2 = 0, sum_hdop = 0;
  int n = 0, invalid = 0;
  for (int k = 0; k < 3000; ++k) {
    GpsFix f = gps.fix(s, k, k);
    if (!f.valid) {
      ++invalid;
      EXPECT_TRUE(k >= 100 && k < 110) << k;
      continue;
    }
    Eigen::Vector3d p = geo.toEnu(f.lat_deg, f.lon_deg, f.alt_msl_m + f.geoid_separation_m);
    Eigen::Vector3d e = p - s.position_enu_m;
    sum_h2 += e.x() * e.x() + e.y() * e.y();
    sum_v2 += e.z() * e.z();
    sum_hdop += f.hdop;
    EXPECT_GE(f.hdop, c.hdop_min - 1e-9);
    EXPECT_LE(f.hdop, c.hdop_max + 1e-9);
    ++n;
  }
  EXPECT_EQ(invalid, 10);
  double h_rms = std::sqrt(sum_h2 / n), v_rms = std::sqrt(sum_v2 / n);
  EXPECT_NEAR(h_rms, 2.5, 0.5) << "mean hdop " << sum_hdop / n;  // about 2.5 m horizontal
  EXPECT_NEAR(v_rms / (h_rms / std::sqrt(2.0)), 1.5, 0.3);         // vertical 1.5x worse per axis
}

TEST(GpsModel, HdopBurstRaisesHdop) {
  Geodesy geo{GeoConfig()};
  GpsModelConfig c;
  c.hdop_burst_start_s = 20;
  c.hdop_burst_duration_s = 5;
  c.hdop_burst_value = 7.5;
  GpsModel gps(c, geo, 1, 150);
  EXPECT_DOUBLE_EQ(gps.hdopAt(22), 7.5);
  EXPECT_LE(gps.hdopAt(30), c.hdop_max);
}

TEST(Nmea, SentencesHaveValidChecksumsAndParseBack) {
  Geodesy geo{GeoConfig()};
  GpsModel gps(GpsModelConfig(), geo, 3, 150);
  VehicleState s;
  s.position_enu_m = Eigen::Vector3d(250, 120, 45);
  s.velocity_enu_mps = Eigen::Vector3d(10, -12, 0.5);
  GpsFix f = gps.fix(s, 17.0, 17.0);
  ASSERT_TRUE(f.valid);
  char buf[256];
  std::vector<std::string> all;
  ASSERT_GT(writeGga(f, buf, sizeof buf), 0u);
  std::string gga = buf;
  all.push_back(gga);
  ASSERT_GT(writeGsa(f, buf, sizeof buf), 0u);
  all.push_back(buf);
  for (int i = 0; i < gsvCount(f); ++i) {
    ASSERT_GT(writeGsv(f, i, buf, sizeof buf), 0u);
    all.push_back(buf);
  }
  ASSERT_GT(writeRmc(f, buf, sizeof buf), 0u);
  std::string rmc = buf;
  all.push_back(rmc);
  ASSERT_GT(writeVtg(f, buf, sizeof buf), 0u);
  all.push_back(buf);
  for (const std::string& x : all) {
    EXPECT_TRUE(checksumValid(x)) << x;
    EXPECT_LE(x.size(), 82u) << x;  // NMEA 0183 limit
  }
  EXPECT_EQ(all.size(), 4u + 3u);    // GGA GSA GSV x3 RMC VTG

  std::vector<std::string> g = fields(gga);
  ASSERT_EQ(g[0], "GPGGA");
  EXPECT_EQ(g[1], "100017.000");  // 10:00:00 UTC start + 17 s
  EXPECT_NEAR(nmeaDeg(g[2], g[3], 2), f.lat_deg, 1e-6);
  EXPECT_NEAR(nmeaDeg(g[4], g[5], 3), f.lon_deg, 1e-6);
  EXPECT_EQ(g[6], "1");
  EXPECT_NEAR(std::stod(g[8]), f.hdop, 0.051);
  EXPECT_NEAR(std::stod(g[9]), f.alt_msl_m, 0.051);
  EXPECT_NEAR(std::stod(g[11]), 40.0, 1e-9);
  // the fix is the truth within the GPS noise
  Eigen::Vector3d p = geo.toEnu(nmeaDeg(g[2], g[3], 2), nmeaDeg(g[4], g[5], 3), std::stod(g[9]) + 40.0);
  EXPECT_LT((p - s.position_enu_m).head<2>().norm(), 12.0);

  std::vector<std::string> r = fields(rmc);
  EXPECT_EQ(r[2], "A");
  EXPECT_EQ(r[9], "150615");
  double speed_mps = std::stod(r[7]) * 1852.0 / 3600.0;
  EXPECT_NEAR(speed_mps, std::hypot(10.0, 12.0), 0.5);
  double course = std::stod(r[8]);
  EXPECT_NEAR(course, std::atan2(10.0, -12.0) * 180 / M_PI, 3.0);  // clockwise from north
}

TEST(Nmea, NoFixSentencesDuringOutage) {
  Geodesy geo{GeoConfig()};
  GpsModelConfig c;
  c.outage_start_s = 0;
  GpsModel gps(c, geo, 3, 150);
  GpsFix f = gps.fix(VehicleState(), 1.0, 1.0);
  ASSERT_FALSE(f.valid);
  char buf[256];
  ASSERT_GT(writeGga(f, buf, sizeof buf), 0u);
  EXPECT_EQ(fields(buf)[6], "0");
  EXPECT_TRUE(checksumValid(buf));
  ASSERT_GT(writeRmc(f, buf, sizeof buf), 0u);
  EXPECT_EQ(fields(buf)[2], "V");
  EXPECT_TRUE(checksumValid(buf));
}
