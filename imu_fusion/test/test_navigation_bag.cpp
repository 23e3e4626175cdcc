// The navigation core over a real recording: robot_localization's test1 bag (a
// Clearpath Husky outdoors for 395 s, /imu/data at 30 Hz with orientation, /fix at
// 2.5 Hz). No truth: the fused track must stay finite, consistent with the GPS track
// and not diverge. Skipped (with the reason) when the data directory is absent.
#include "imu_fusion/navigation/navigator.h"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace nav = imu_fusion::navigation;
using nav::Vec3;

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  if (env && *env) return env;
#ifdef IMU_STACK_DATA_DIR
  return IMU_STACK_DATA_DIR;
#else
  return "";
#endif
}

nav::ImuSample toSample(const sensor_msgs::Imu& m) {
  nav::ImuSample s;
  s.t_s = m.header.stamp.toSec();
  s.accel_mps2 = Vec3(m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z);
  s.gyro_rps = Vec3(m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z);
  if (m.orientation_covariance[0] >= 0.0) {
    s.has_orientation = true;
    s.orientation_world_imu = nav::Quat(m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z);
    s.orientation_variance_rad2 = m.orientation_covariance[0];
  }
  return s;
}

nav::GpsFix toFix(const sensor_msgs::NavSatFix& m) {
  nav::GpsFix f;
  f.t_s = m.header.stamp.toSec();
  f.latitude_deg = m.latitude;
  f.longitude_deg = m.longitude;
  f.altitude_m = m.altitude;
  f.has_fix = m.status.status >= sensor_msgs::NavSatStatus::STATUS_FIX;
  f.covariance_known = m.position_covariance_type != sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) f.covariance_enu_m2(r, c) = m.position_covariance[3 * r + c];
  return f;
}

}  // namespace

TEST(NavigationBag, HuskyOutdoorTrackFollowsGpsWithoutDivergence) {
  const std::string path = dataDir() + "/bags/robot_localization_test1.bag";
  if (!std::ifstream(path).good()) GTEST_SKIP() << "real data not found: " << path << " (set IMU_STACK_DATA_DIR)";

  // A ground robot with a 30 Hz consumer IMU: noisier than the aircraft board, so the
  // process noise is raised; everything else is the default configuration.
  nav::NavigatorConfig cfg;
  cfg.process_noise.accel_noise_density_mps2_rthz = 0.05;
  cfg.process_noise.gyro_noise_density_rps_rthz = 0.005;
  cfg.accel_lever_arm_m.setZero();
  nav::Navigator navr(cfg);
  // A second filter sees the same data but loses GPS for 10 s in the middle of the run
  // (the robot is moving then): its dead-reckoned position when the GPS comes back.
  nav::Navigator dr(cfg);
  double t_first = -1.0, outage_diff = -1.0;
  const double outage_start_s = 100.0, outage_len_s = 10.0;

  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/imu/data", "/fix"}));
  int n_imu = 0, n_fix = 0, n_cmp = 0;
  double sum_sq = 0.0, max_diff = 0.0, path_len = 0.0;
  bool finite = true, have_prev = false;
  Vec3 prev = Vec3::Zero(), lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  Vec3 gps_lo = Vec3::Constant(1e9), gps_hi = Vec3::Constant(-1e9);
  for (const rosbag::MessageInstance& mi : view) {
    if (sensor_msgs::Imu::ConstPtr m = mi.instantiate<sensor_msgs::Imu>()) {
      navr.addImu(toSample(*m));
      dr.addImu(toSample(*m));
      ++n_imu;
    } else if (sensor_msgs::NavSatFix::ConstPtr m = mi.instantiate<sensor_msgs::NavSatFix>()) {
      const nav::GpsFix f = toFix(*m);
      if (t_first < 0.0) t_first = f.t_s;
      const double t_rel = f.t_s - t_first;
      if (t_rel < outage_start_s || t_rel >= outage_start_s + outage_len_s) {
        if (outage_diff < 0.0 && t_rel >= outage_start_s + outage_len_s && dr.running()) {
          const Vec3 g = dr.datum().toEnu(f.latitude_deg, f.longitude_deg, f.altitude_m);
          outage_diff = (dr.output().state.position_m - g).head<2>().norm();
        }
        dr.addGpsFix(f);
      }
      const nav::InputResult r = navr.addGpsFix(f);
      ++n_fix;
      if (!navr.running() || r == nav::InputResult::kUsedForInit) continue;
      const nav::NavOutput o = navr.output();
      finite = finite && o.state.position_m.allFinite() && o.covariance.allFinite() && o.odom_position_m.allFinite();
      // Horizontal difference between the fused track and this fix.
      const Vec3 g = navr.datum().toEnu(f.latitude_deg, f.longitude_deg, f.altitude_m);
      const double d = (o.state.position_m - g).head<2>().norm();
      sum_sq += d * d;
      max_diff = std::max(max_diff, d);
      ++n_cmp;
      lo = lo.cwiseMin(o.state.position_m);
      hi = hi.cwiseMax(o.state.position_m);
      gps_lo = gps_lo.cwiseMin(g);
      gps_hi = gps_hi.cwiseMax(g);
      if (have_prev) path_len += (o.state.position_m - prev).head<2>().norm();
      prev = o.state.position_m;
      have_prev = true;
    }
  }
  const double rms = std::sqrt(sum_sq / std::max(n_cmp, 1));
  const Vec3 ext = hi - lo, gps_ext = gps_hi - gps_lo;
  const auto& c = navr.counters();
  std::printf("Husky bag: %d IMU, %d fixes; fused track extent %.1f x %.1f m (GPS %.1f x %.1f m), path %.0f m; "
              "horizontal difference to GPS RMS %.2f m, max %.2f m; fixes gated %lu, re-acquired %lu; "
              "orientation updates %lu (gated %lu)\n",
              n_imu, n_fix, ext.x(), ext.y(), gps_ext.x(), gps_ext.y(), path_len, rms, max_diff,
              static_cast<unsigned long>(c.get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate)),
              static_cast<unsigned long>(c.get(nav::Sensor::kGpsFix, nav::InputResult::kResetGpsReacquired)),
              static_cast<unsigned long>(c.get(nav::Sensor::kOrientation, nav::InputResult::kAccepted)),
              static_cast<unsigned long>(c.get(nav::Sensor::kOrientation, nav::InputResult::kRejectedGate)));
  std::printf("Husky bag, 10 s GPS outage from t = %.0f s: horizontal difference to GPS at its return %.2f m\n",
              outage_start_s, outage_diff);
  EXPECT_GE(outage_diff, 0.0);
  EXPECT_LT(outage_diff, 10.0);
  ASSERT_GT(n_imu, 10000);
  ASSERT_GT(n_fix, 900);
  EXPECT_TRUE(navr.running());
  EXPECT_TRUE(finite);
  EXPECT_GT(n_cmp, 900);
  EXPECT_LT(rms, 3.0);
  EXPECT_LT(max_diff, 10.0);
  // It went somewhere: the fused track spans what the GPS track spans.
  EXPECT_NEAR(ext.head<2>().norm(), gps_ext.head<2>().norm(), 10.0);
  EXPECT_GT(ext.head<2>().norm(), 50.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
