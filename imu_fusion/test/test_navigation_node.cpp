// rostest of navigation_node: a synthetic flight (the ROS-free simulator of the gtests)
// published as imu/data_raw (in a rotated imu_link), imu/mag, gps/fix, gps/vel in real
// time; checks that odometry/filtered is published, finite, with a positive definite
// covariance and near the truth, that tf map -> odom -> base_link exists, that
// gps/filtered and odometry/naive come too, that accel/filtered (base_link) follows the
// flight's body acceleration and starts only once the filter runs, and that ~reset works.
#include "test_navigation_flight_sim.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/AccelWithCovarianceStamped.h>
#include <imu_stack_msgs/Altitude.h>
#include <geometry_msgs/TwistStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

namespace nav = imu_fusion::navigation;
using nav::Quat;
using nav::Vec3;

namespace {

struct Received {
  nav_msgs::Odometry last_odom;
  int n_odom = 0, n_naive = 0, n_fix = 0;
  bool all_finite = true, cov_positive = true;
  std::vector<geometry_msgs::AccelWithCovarianceStamped> accel;
};

void checkOdom(const nav_msgs::Odometry& o, Received& r) {
  ++r.n_odom;
  r.last_odom = o;
  const auto& p = o.pose.pose.position;
  const auto& q = o.pose.pose.orientation;
  r.all_finite = r.all_finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(q.w) &&
                 std::isfinite(o.twist.twist.linear.x);
  Eigen::Matrix<double, 6, 6> P, T;
  for (int i = 0; i < 36; ++i) {
    P(i / 6, i % 6) = o.pose.covariance[i];
    T(i / 6, i % 6) = o.twist.covariance[i];
    r.all_finite = r.all_finite && std::isfinite(o.pose.covariance[i]) && std::isfinite(o.twist.covariance[i]);
  }
  r.cov_positive = r.cov_positive && Eigen::LLT<Eigen::Matrix<double, 6, 6>>(P).info() == Eigen::Success &&
                   Eigen::LLT<Eigen::Matrix<double, 6, 6>>(T).info() == Eigen::Success;
}

}  // namespace

TEST(NavigationNode, PublishesOdometryTfAndFilteredFix) {
  ros::NodeHandle nh;
  Received rx;
  ros::Subscriber s1 = nh.subscribe<nav_msgs::Odometry>("odometry/filtered", 100,
                                                        [&](const nav_msgs::Odometry::ConstPtr& m) { checkOdom(*m, rx); });
  ros::Subscriber s2 = nh.subscribe<nav_msgs::Odometry>("odometry/naive", 100,
                                                        [&](const nav_msgs::Odometry::ConstPtr&) { ++rx.n_naive; });
  ros::Subscriber s3 = nh.subscribe<sensor_msgs::NavSatFix>("gps/filtered", 100,
                                                            [&](const sensor_msgs::NavSatFix::ConstPtr&) { ++rx.n_fix; });
  std::mutex accel_mutex;
  ros::Subscriber s4 = nh.subscribe<geometry_msgs::AccelWithCovarianceStamped>(
      "accel/filtered", 1000, [&](const geometry_msgs::AccelWithCovarianceStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(accel_mutex);
        rx.accel.push_back(*m);
      });
  // The navigation filter's own status: it says when the barometer fell silent.
  std::mutex diag_mutex;
  std::vector<std::string> nav_status;
  ros::Subscriber s5 = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(diag_mutex);
        for (const auto& s : m->status)
          if (s.hardware_id == "navigation") nav_status.push_back(s.message);
      });
  ros::Publisher alt_pub = nh.advertise<imu_stack_msgs::Altitude>("altitude/baro", 100);
  ros::Publisher imu_pub = nh.advertise<sensor_msgs::Imu>("imu/data_raw", 1000);
  ros::Publisher mag_pub = nh.advertise<sensor_msgs::MagneticField>("imu/mag", 200);
  ros::Publisher fix_pub = nh.advertise<sensor_msgs::NavSatFix>("gps/fix", 10);
  ros::Publisher vel_pub = nh.advertise<geometry_msgs::TwistStamped>("gps/vel", 10);

  // The IMU is mounted turned by 180 deg about z: the node must use the static tf.
  const Quat q_body_imu(Eigen::AngleAxisd(M_PI, Vec3::UnitZ()));
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped mount;
  mount.header.stamp = ros::Time::now();
  mount.header.frame_id = "base_link";
  mount.child_frame_id = "imu_link";
  mount.transform.rotation.w = q_body_imu.w();
  mount.transform.rotation.z = q_body_imu.z();
  // The magnetometer is mounted in its own frame, turned 90 deg about z from imu_link:
  // the node must rotate its readings by tf (unrotated, the heading would be 90 deg off).
  const Quat q_imu_mag(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  geometry_msgs::TransformStamped mag_mount;
  mag_mount.header.stamp = mount.header.stamp;
  mag_mount.header.frame_id = "imu_link";
  mag_mount.child_frame_id = "mag_link";
  mag_mount.transform.rotation.w = q_imu_mag.w();
  mag_mount.transform.rotation.z = q_imu_mag.z();
  static_tf.sendTransform(std::vector<geometry_msgs::TransformStamped>{mount, mag_mount});

  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);

  nav_sim::SimConfig sc;
  sc.rest_s = 3.0;
  std::vector<nav_sim::Segment> segs = {{6.0, 2.5, 0.0, 0.0}, {6.0, 0.0, 0.15, 0.1}};
  const nav_sim::FlightSim sim(sc, segs);
  // Let the node connect.
  for (int i = 0; i < 50 && (imu_pub.getNumSubscribers() == 0 || fix_pub.getNumSubscribers() == 0); ++i) {
    ros::WallDuration(0.1).sleep();
  }
  ASSERT_GT(imu_pub.getNumSubscribers(), 0u);

  const ros::Time t0 = ros::Time::now();
  const ros::WallTime w0 = ros::WallTime::now();
  const Quat q_imu_body = q_body_imu.conjugate();
  double first_fix_t_s = -1.0;
  for (const nav_sim::Event& e : sim.events()) {
    if (e.type == nav_sim::EventType::kGpsFix && first_fix_t_s < 0.0) first_fix_t_s = e.t_s;
    // Real time: a burst is fine, the stamps carry the timing.
    const double ahead = e.t_s - (ros::WallTime::now() - w0).toSec();
    if (ahead > 0.002) ros::WallDuration(ahead).sleep();
    const ros::Time stamp = t0 + ros::Duration(e.t_s);
    switch (e.type) {
      case nav_sim::EventType::kImu: {
        sensor_msgs::Imu m;
        m.header.stamp = stamp;
        m.header.frame_id = "imu_link";
        const Vec3 a = q_imu_body * e.imu.accel_mps2, w = q_imu_body * e.imu.gyro_rps;
        m.linear_acceleration.x = a.x();
        m.linear_acceleration.y = a.y();
        m.linear_acceleration.z = a.z();
        m.angular_velocity.x = w.x();
        m.angular_velocity.y = w.y();
        m.angular_velocity.z = w.z();
        m.orientation_covariance[0] = -1.0;  // REP 145: no orientation
        imu_pub.publish(m);
        break;
      }
      case nav_sim::EventType::kMag: {
        sensor_msgs::MagneticField m;
        m.header.stamp = stamp;
        m.header.frame_id = "mag_link";
        const Vec3 b = q_imu_mag.conjugate() * (q_imu_body * e.mag.field_t);
        m.magnetic_field.x = b.x();
        m.magnetic_field.y = b.y();
        m.magnetic_field.z = b.z();
        mag_pub.publish(m);
        break;
      }
      case nav_sim::EventType::kGpsFix: {
        sensor_msgs::NavSatFix m;
        m.header.stamp = stamp;
        m.header.frame_id = "gps";
        m.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
        m.latitude = e.fix.latitude_deg;
        m.longitude = e.fix.longitude_deg;
        m.altitude = e.fix.altitude_m;
        for (int i = 0; i < 9; ++i) m.position_covariance[i] = e.fix.covariance_enu_m2(i / 3, i % 3);
        m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
        fix_pub.publish(m);
        break;
      }
      case nav_sim::EventType::kGpsVel: {
        geometry_msgs::TwistStamped m;
        m.header.stamp = stamp;
        m.twist.linear.x = e.vel.velocity_enu_mps.x();
        m.twist.linear.y = e.vel.velocity_enu_mps.y();
        m.twist.linear.z = e.vel.velocity_enu_mps.z();
        vel_pub.publish(m);
        break;
      }
      case nav_sim::EventType::kBaro: {
        // The barometer for the first 10 s, then silent to the end (5 s).
        if (e.t_s > 10.0) break;
        imu_stack_msgs::Altitude m;
        m.header.stamp = stamp;
        m.altitude_relative_m = e.baro.altitude_msl_m;
        m.altitude_msl_m = e.baro.altitude_msl_m;
        m.altitude_msl_variance_m2 = 0.25;
        alt_pub.publish(m);
        break;
      }
    }
  }
  ros::WallDuration(0.5).sleep();

  {
    // Said by the last status (diagnostics once a second, from the IMU's stamps).
    std::lock_guard<std::mutex> lock(diag_mutex);
    ASSERT_FALSE(nav_status.empty());
    EXPECT_NE(nav_status.back().find("no barometer"), std::string::npos) << nav_status.back();
    EXPECT_NE(nav_status.back().find("height from the GPS alone"), std::string::npos) << nav_status.back();
  }
  EXPECT_GT(rx.n_odom, 100);
  EXPECT_GT(rx.n_naive, 100);
  EXPECT_GT(rx.n_fix, 100);
  EXPECT_TRUE(rx.all_finite);
  EXPECT_TRUE(rx.cov_positive);
  EXPECT_EQ(rx.last_odom.header.frame_id, "map");
  EXPECT_EQ(rx.last_odom.child_frame_id, "base_link");
  // Near the truth at the end (the mounting was applied: a 180 deg error would not be).
  const nav_sim::Truth& tr = sim.truth().back();
  const auto& p = rx.last_odom.pose.pose.position;
  EXPECT_LT((Vec3(p.x, p.y, p.z) - tr.p_m).norm(), 6.0);
  // Heading near the truth's: the magnetometer's frame was honoured.
  const auto& o = rx.last_odom.pose.pose.orientation;
  const Quat q_err = Quat(o.w, o.x, o.y, o.z) * tr.q.conjugate();
  EXPECT_LT(2.0 * std::acos(std::min(1.0, std::fabs(q_err.w()))) * 180.0 / M_PI, 5.0);
  // Twist in base_link: forward speed positive and near the truth's.
  EXPECT_NEAR(rx.last_odom.twist.twist.linear.x, tr.v_mps.norm(), 1.0);

  EXPECT_TRUE(tf_buffer.canTransform("map", "odom", ros::Time(0), ros::Duration(1.0)));
  EXPECT_TRUE(tf_buffer.canTransform("odom", "base_link", ros::Time(0), ros::Duration(1.0)));
  EXPECT_TRUE(tf_buffer.canTransform("map", "base_link", ros::Time(0), ros::Duration(1.0)));

  // accel/filtered: in base_link, finite, never before the filter initialised (at the
  // first fix), and the truth's body acceleration once the biases have had a few seconds.
  std::lock_guard<std::mutex> lock(accel_mutex);
  ASSERT_GT(rx.accel.size(), 100u);
  double err_sq = 0.0, nees_sum = 0.0, accel_sq = 0.0;
  int n = 0;
  for (const auto& m : rx.accel) {
    EXPECT_EQ(m.header.frame_id, "base_link");
    const double t = (m.header.stamp - t0).toSec();
    EXPECT_GE(t, first_fix_t_s - 1e-6);
    const Vec3 a(m.accel.accel.linear.x, m.accel.accel.linear.y, m.accel.accel.linear.z);
    Eigen::Matrix3d C;
    for (int i = 0; i < 9; ++i) C(i / 3, i % 3) = m.accel.covariance[6 * (i / 3) + i % 3];
    ASSERT_TRUE(a.allFinite() && C.allFinite());
    ASSERT_EQ(Eigen::LLT<Eigen::Matrix3d>(C).info(), Eigen::Success);
    const std::size_t k = static_cast<std::size_t>(std::lround(t * sc.imu_rate_hz));
    if (t < first_fix_t_s + 4.0 || k < 1 || k + 1 >= sim.truth().size()) continue;
    const auto& tr = sim.truth();
    const Vec3 truth = tr[k].q.conjugate() * ((tr[k + 1].v_mps - tr[k - 1].v_mps) / (tr[k + 1].t_s - tr[k - 1].t_s));
    const Vec3 d = a - truth;
    err_sq += d.squaredNorm();
    accel_sq += truth.squaredNorm();
    nees_sum += d.dot(C.ldlt().solve(d));
    ++n;
  }
  ASSERT_GT(n, 100);
  const double rmse = std::sqrt(err_sq / n), nees = nees_sum / n;
  std::printf("accel/filtered: %zu messages, %d scored: RMSE %.3f m/s^2 against a truth of RMS %.3f, mean NEES %.2f\n",
              rx.accel.size(), n, rmse, std::sqrt(accel_sq / n), nees);
  EXPECT_LT(rmse, 0.3);
  EXPECT_LT(nees, 6.0);

  ASSERT_TRUE(ros::service::waitForService("navigation_node/reset", ros::Duration(2.0)));
  std_srvs::Empty srv;
  EXPECT_TRUE(ros::service::call("navigation_node/reset", srv));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_navigation_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  spinner.stop();
  return r;
}
