// rostest of navigation_node's control: a stationary, level aircraft (IMU 100 Hz, mag,
// GPS 1 Hz at one point) published in real time by a thread of the test; each service
// is called with bad requests (refused, with the reason, nothing moved) and good ones
// (odometry/filtered and gps/filtered where they should be right after).
#include "imu_fusion/navigation/local_datum.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <dynamic_reconfigure/Reconfigure.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <gtest/gtest.h>
#include <imu_stack_msgs/SetDatum.h>
#include <imu_stack_msgs/SetPose.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

namespace nav = imu_fusion::navigation;
using nav::Vec3;

namespace {

constexpr double kLat = 50.0614, kLon = 19.9366, kAlt = 300.0;

/// The stationary aircraft: level, nose east (ENU identity), at (kLat, kLon, kAlt).
class Aircraft {
 public:
  explicit Aircraft(ros::NodeHandle& nh)
      : imu_(nh.advertise<sensor_msgs::Imu>("imu/data_raw", 200)),
        mag_(nh.advertise<sensor_msgs::MagneticField>("imu/mag", 50)),
        fix_(nh.advertise<sensor_msgs::NavSatFix>("gps/fix", 5)),
        vel_(nh.advertise<geometry_msgs::TwistStamped>("gps/vel", 5)),
        thread_([this] { run(); }) {}
  ~Aircraft() {
    stop_ = true;
    thread_.join();
  }
  bool connected() const { return imu_.getNumSubscribers() > 0 && fix_.getNumSubscribers() > 0; }

 private:
  void run() {
    for (int i = 0; !stop_ && ros::ok(); ++i) {
      const ros::Time t = ros::Time::now();
      sensor_msgs::Imu m;
      m.header.stamp = t;
      m.header.frame_id = "base_link";
      m.linear_acceleration.z = 9.80665;
      m.orientation_covariance[0] = -1.0;
      imu_.publish(m);
      if (i % 4 == 0) {
        sensor_msgs::MagneticField b;
        b.header = m.header;
        b.magnetic_field.y = 20e-6;
        b.magnetic_field.z = -45e-6;
        mag_.publish(b);
      }
      if (i % 100 == 50) {
        sensor_msgs::NavSatFix f;
        f.header.stamp = t;
        f.header.frame_id = "gps";
        f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
        f.latitude = kLat;
        f.longitude = kLon;
        f.altitude = kAlt;
        f.position_covariance[0] = f.position_covariance[4] = 4.0;
        f.position_covariance[8] = 9.0;
        f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
        fix_.publish(f);
        geometry_msgs::TwistStamped v;
        v.header.stamp = t;
        vel_.publish(v);
      }
      ros::WallDuration(0.01).sleep();
    }
  }
  ros::Publisher imu_, mag_, fix_, vel_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// The latest odometry/filtered, gps/filtered and the navigation diagnostics.
struct Outputs {
  std::mutex m;
  nav_msgs::Odometry odom;
  sensor_msgs::NavSatFix fix;
  std::string gate, resets;
  int n_odom = 0;
  bool all_finite = true;

  void onOdom(const nav_msgs::Odometry& o) {
    std::lock_guard<std::mutex> l(m);
    odom = o;
    ++n_odom;
    const auto& p = o.pose.pose.position;
    all_finite = all_finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
                 std::isfinite(o.pose.pose.orientation.w) && std::isfinite(o.pose.covariance[0]);
  }
  void onDiag(const diagnostic_msgs::DiagnosticArray& a) {
    std::lock_guard<std::mutex> l(m);
    for (const auto& s : a.status) {
      for (const auto& kv : s.values) {
        if (kv.key == "gps gate (chi-square, 3 dof)") gate = kv.value;
        if (kv.key == "resets") resets = kv.value;
      }
    }
  }
  /// The first odometry stamped after `after` (within `timeout_s`).
  bool odomAfter(const ros::Time& after, nav_msgs::Odometry* out, double timeout_s = 2.0) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::WallTime::now() < end) {
      {
        std::lock_guard<std::mutex> l(m);
        if (n_odom > 0 && odom.header.stamp > after) {
          *out = odom;
          return true;
        }
      }
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }
  sensor_msgs::NavSatFix lastFix() {
    std::lock_guard<std::mutex> l(m);
    return fix;
  }
};

Vec3 position(const nav_msgs::Odometry& o) {
  return Vec3(o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z);
}

double yaw(const nav_msgs::Odometry& o) {
  const auto& q = o.pose.pose.orientation;
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

imu_stack_msgs::SetPose poseRequest(const std::string& frame, const Vec3& p, double yaw_rad = 0.0) {
  imu_stack_msgs::SetPose s;
  s.request.pose.header.frame_id = frame;
  s.request.pose.pose.pose.position.x = p.x();
  s.request.pose.pose.pose.position.y = p.y();
  s.request.pose.pose.pose.position.z = p.z();
  s.request.pose.pose.pose.orientation.w = std::cos(0.5 * yaw_rad);
  s.request.pose.pose.pose.orientation.z = std::sin(0.5 * yaw_rad);
  for (int i = 0; i < 6; ++i) s.request.pose.pose.covariance[7 * i] = i < 3 ? 1.0 : 0.01;
  return s;
}

/// Calls ~set_pose; the answer, and the odometry published after it.
bool callSetPose(imu_stack_msgs::SetPose& s, Outputs& out, nav_msgs::Odometry* after) {
  EXPECT_TRUE(ros::service::call("navigation_node/set_pose", s));
  if (!s.response.success) return false;
  EXPECT_TRUE(out.odomAfter(ros::Time::now(), after));
  return true;
}

}  // namespace

TEST(NavigationControlNode, ServicesRefuseBadRequestsAndMoveTheState) {
  ros::NodeHandle nh;
  Outputs out;
  ros::Subscriber s1 = nh.subscribe<nav_msgs::Odometry>("odometry/filtered", 50,
                                                        [&](const nav_msgs::Odometry::ConstPtr& m) { out.onOdom(*m); });
  ros::Subscriber s2 = nh.subscribe<sensor_msgs::NavSatFix>("gps/filtered", 50, [&](const sensor_msgs::NavSatFix::ConstPtr& m) {
    std::lock_guard<std::mutex> l(out.m);
    out.fix = *m;
  });
  ros::Subscriber s3 = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 50, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) { out.onDiag(*m); });
  ros::Publisher topic_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("set_pose", 1);
  ASSERT_TRUE(ros::service::waitForService("navigation_node/set_pose", ros::Duration(10.0)));
  // map <- pad: 100 m east, turned 90 deg.
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped pad_tf;
  pad_tf.header.stamp = ros::Time::now();
  pad_tf.header.frame_id = "map";
  pad_tf.child_frame_id = "pad";
  pad_tf.transform.translation.x = 100.0;
  pad_tf.transform.rotation.w = std::cos(M_PI / 4);
  pad_tf.transform.rotation.z = std::sin(M_PI / 4);
  static_tf.sendTransform(pad_tf);
  Aircraft aircraft(nh);
  for (int i = 0; i < 100 && !aircraft.connected(); ++i) ros::WallDuration(0.05).sleep();
  ASSERT_TRUE(aircraft.connected());

  // Not running yet (the first fix comes after 0.5 s, the rest window takes 1 s): refused.
  imu_stack_msgs::SetPose early = poseRequest("map", Vec3(1, 2, 3));
  ASSERT_TRUE(ros::service::call("navigation_node/set_pose", early));
  EXPECT_FALSE(early.response.success);
  EXPECT_NE(early.response.message.find("not running"), std::string::npos) << early.response.message;

  nav_msgs::Odometry o;
  ASSERT_TRUE(out.odomAfter(ros::Time(0), &o, 10.0)) << "the filter never initialised";
  EXPECT_LT(position(o).norm(), 1.0);

  // ---- ~set_pose: bad requests, each refused with its reason, nothing moved.
  struct Bad {
    imu_stack_msgs::SetPose s;
    std::string why;
  };
  std::vector<Bad> bad;
  bad.push_back({poseRequest("map", Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0)), "not finite"});
  bad.push_back({poseRequest("", Vec3(1, 0, 0)), "frame_id empty"});
  bad.push_back({poseRequest("nowhere", Vec3(1, 0, 0)), "tf cannot transform"});
  bad.push_back({poseRequest("map", Vec3(1, 0, 0)), "positive semidefinite"});
  bad.back().s.request.pose.pose.covariance[1] = bad.back().s.request.pose.pose.covariance[6] = 5.0;
  bad.push_back({poseRequest("map", Vec3(1, 0, 0)), "not symmetric"});
  bad.back().s.request.pose.pose.covariance[1] = 0.5;
  bad.push_back({poseRequest("map", Vec3(1, 0, 0)), "unit quaternion"});
  bad.back().s.request.pose.pose.pose.orientation.w = 0.5;
  bad.push_back({poseRequest("map", Vec3(3e5, 0, 0)), "from the datum"});
  for (Bad& b : bad) {
    ASSERT_TRUE(ros::service::call("navigation_node/set_pose", b.s));
    EXPECT_FALSE(b.s.response.success) << b.why;
    EXPECT_NE(b.s.response.message.find(b.why), std::string::npos) << b.s.response.message;
  }
  ASSERT_TRUE(out.odomAfter(ros::Time::now(), &o));
  EXPECT_LT(position(o).norm(), 1.0) << "a refused request moved the state";

  // ---- ~set_pose in map: the state is there at once, the filtered fix with it.
  imu_stack_msgs::SetPose good = poseRequest("map", Vec3(10.0, -5.0, 2.0), 0.5);
  ASSERT_TRUE(callSetPose(good, out, &o)) << good.response.message;
  EXPECT_LT((position(o) - Vec3(10.0, -5.0, 2.0)).norm(), 0.1);
  EXPECT_NEAR(yaw(o), 0.5, 0.01);
  EXPECT_NEAR(o.pose.covariance[0], 1.0, 0.1);
  EXPECT_NEAR(o.twist.twist.linear.x, 0.0, 0.05);
  nav::LocalDatum datum;
  ASSERT_TRUE(datum.set(kLat, kLon, kAlt));  // the first fix was the origin
  ros::WallDuration(0.1).sleep();
  const sensor_msgs::NavSatFix gf = out.lastFix();
  EXPECT_LT((datum.toEnu(gf.latitude, gf.longitude, gf.altitude) - Vec3(10.0, -5.0, 2.0)).norm(), 0.2);

  // ---- ~set_pose in a frame tf knows: map <- pad is 100 m east, turned 90 deg.
  imu_stack_msgs::SetPose pad = poseRequest("pad", Vec3(0.0, 10.0, 0.0));
  ASSERT_TRUE(callSetPose(pad, out, &o)) << pad.response.message;
  EXPECT_LT((position(o) - Vec3(90.0, 0.0, 0.0)).norm(), 0.1);
  EXPECT_NEAR(yaw(o), M_PI / 2, 0.01);

  // ---- the set_pose topic (robot_localization's): same effect.
  {
    const ros::Time t = ros::Time::now();
    geometry_msgs::PoseWithCovarianceStamped m = poseRequest("map", Vec3(-3.0, 4.0, 0.0)).request.pose;
    topic_pub.publish(m);
    ros::WallTime end = ros::WallTime::now() + ros::WallDuration(3.0);
    bool moved = false;
    while (!moved && ros::WallTime::now() < end) {
      moved = out.odomAfter(t, &o) && (position(o) - Vec3(-3.0, 4.0, 0.0)).norm() < 0.2;
      if (!moved) topic_pub.publish(m);  // until the subscription is connected
    }
    EXPECT_TRUE(moved) << "set_pose topic: odometry at " << position(o).transpose();
  }

  // ---- ~set_datum: bad ones refused; a good one re-expresses the state, same place.
  imu_stack_msgs::SetDatum d;
  d.request.latitude_deg = 91.0;
  d.request.longitude_deg = kLon;
  d.request.altitude_m = kAlt;
  ASSERT_TRUE(ros::service::call("navigation_node/set_datum", d));
  EXPECT_FALSE(d.response.success);
  EXPECT_NE(d.response.message.find("latitude"), std::string::npos) << d.response.message;
  d.request.latitude_deg = kLat;
  d.request.altitude_m = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(ros::service::call("navigation_node/set_datum", d));
  EXPECT_FALSE(d.response.success);
  ASSERT_TRUE(out.odomAfter(ros::Time::now(), &o));
  const Vec3 p_before = position(o);
  const sensor_msgs::NavSatFix fix_before = out.lastFix();
  d.request.latitude_deg = kLat - 0.01;  // 1.11 km south: the state moves 1.11 km north
  d.request.altitude_m = kAlt - 20.0;
  ASSERT_TRUE(ros::service::call("navigation_node/set_datum", d));
  EXPECT_TRUE(d.response.success) << d.response.message;
  ASSERT_TRUE(out.odomAfter(ros::Time::now(), &o));
  nav::LocalDatum moved;
  ASSERT_TRUE(moved.set(kLat - 0.01, kLon, kAlt - 20.0));
  const Vec3 expect = moved.toEnu(fix_before.latitude, fix_before.longitude, fix_before.altitude);
  EXPECT_GT(position(o).y() - p_before.y(), 1100.0);
  EXPECT_LT((position(o) - expect).norm(), 0.2) << position(o).transpose() << " vs " << expect.transpose();
  ros::WallDuration(0.1).sleep();
  const sensor_msgs::NavSatFix fix_after = out.lastFix();
  EXPECT_NEAR(fix_after.latitude, fix_before.latitude, 2e-6);
  EXPECT_NEAR(fix_after.longitude, fix_before.longitude, 2e-6);

  // ---- dynamic_reconfigure: the gate follows gate_probability (chi-square 3 dof, 0.99).
  dynamic_reconfigure::Reconfigure rc;
  dynamic_reconfigure::DoubleParameter gp;
  gp.name = "gate_probability";
  gp.value = 0.99;
  rc.request.config.doubles.push_back(gp);
  ASSERT_TRUE(ros::service::call("navigation_node/set_parameters", rc));
  double applied = -1.0;
  for (const auto& x : rc.response.config.doubles)
    if (x.name == "gate_probability") applied = x.value;
  EXPECT_DOUBLE_EQ(applied, 0.99);
  std::string gate;
  for (int i = 0; i < 60; ++i) {
    {
      std::lock_guard<std::mutex> l(out.m);
      gate = out.gate;
    }
    if (!gate.empty() && std::fabs(std::stod(gate) - 11.3449) < 1e-3) break;
    ros::WallDuration(0.05).sleep();
  }
  ASSERT_FALSE(gate.empty()) << "no navigation diagnostics";
  EXPECT_NEAR(std::stod(gate), 11.3449, 1e-3);

  // ---- ~reset: back to initialisation; the new start is at the fix, around the datum
  // set above (kept), not at the pose set before.
  std_srvs::Empty e;
  const ros::Time t_reset = ros::Time::now();
  ASSERT_TRUE(ros::service::call("navigation_node/reset", e));
  // (An output already on its way when the reset came may arrive just after t_reset.)
  ASSERT_TRUE(out.odomAfter(t_reset + ros::Duration(0.2), &o, 10.0));
  EXPECT_GT((o.header.stamp - t_reset).toSec(), 0.5) << "published before re-initialising";
  const Vec3 fix_enu = moved.toEnu(kLat, kLon, kAlt);
  EXPECT_LT((position(o) - fix_enu).norm(), 1.0) << position(o).transpose() << " vs " << fix_enu.transpose();
  std::lock_guard<std::mutex> l(out.m);
  EXPECT_TRUE(out.all_finite);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_navigation_control_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int r = RUN_ALL_TESTS();
  spinner.stop();
  return r;
}
