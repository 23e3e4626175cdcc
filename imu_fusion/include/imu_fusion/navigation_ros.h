// ROS wrapper of the navigation core: parameters, subscriptions, odometry/tf/NavSatFix
// publishing, diagnostics and the reset service. All estimation is in Navigator.
#pragma once

#include "imu_fusion/aided_attitude.h"
#include "imu_fusion/navigation/navigator.h"

#include "imu_fusion/NavigationConfig.h"

#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/AccelWithCovarianceStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <imu_stack_msgs/Altitude.h>
#include <imu_stack_msgs/GeoidSeparation.h>
#include <imu_stack_msgs/SetDatum.h>
#include <imu_stack_msgs/SetPose.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/transform_listener.h>

#include <limits>
#include <memory>
#include <string>

namespace imu_fusion {

class NavigationRos {
 public:
  NavigationRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void loadParameters();
  bool resolveImuMounting(const std::string& imu_frame, const ros::Time& stamp);
  void onImu(const sensor_msgs::Imu::ConstPtr& msg);
  void onMag(const sensor_msgs::MagneticField::ConstPtr& msg);
  bool magToImuFrame(const std::string& mag_frame, navigation::Vec3& field);
  void onFix(const sensor_msgs::NavSatFix::ConstPtr& msg);
  void onVelocity(const geometry_msgs::TwistStamped::ConstPtr& msg);
  void onAltitude(const imu_stack_msgs::Altitude::ConstPtr& msg);
  void onGeoidSeparation(const imu_stack_msgs::GeoidSeparation::ConstPtr& msg);
  /// Take-off altitude MSL + geoid separation into the core's ellipsoidal take-off
  /// height, once both are known and before the filter initialises.
  void applyTakeoffAltitude();
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  void publish(const ros::Time& stamp);
  // accel/filtered: gravity-free acceleration in base_link; false (and counted) when not finite.
  bool publishAcceleration(const navigation::NavOutput& o, const ros::Time& stamp);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void warnRejected(navigation::Sensor sensor, navigation::InputResult r);
  // Control from outside: ~set_pose (and the set_pose topic), ~set_datum, and the
  // dynamic_reconfigure of the tunables (README "Services", "Parameters").
  void advertiseControl();
  navigation::ControlResult setPose(const geometry_msgs::PoseWithCovarianceStamped& pose, bool keep_velocity);
  bool onSetPose(imu_stack_msgs::SetPose::Request& req, imu_stack_msgs::SetPose::Response& res);
  void onSetPoseTopic(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  bool onSetDatum(imu_stack_msgs::SetDatum::Request& req, imu_stack_msgs::SetDatum::Response& res);
  void onReconfigure(NavigationConfig& config, uint32_t level);
  // imu/data_nav: the filter's attitude of the IMU frame, while GPS-aided (README
  // "GPS-aided attitude"); the AHRS node carries it onto imu/data.
  void loadAttitudeOfferParameters();
  void offerAttitude(const sensor_msgs::Imu& imu);

  ros::NodeHandle nh_, pnh_;
  navigation::NavigatorConfig cfg_;
  std::unique_ptr<navigation::Navigator> nav_;

  std::string map_frame_ = "map", odom_frame_ = "odom", base_frame_ = "base_link";
  std::string imu_topic_ = "imu/data_raw";
  bool publish_tf_ = true, publish_map_odom_ = true, naive_mode_ = false;
  double publish_rate_hz_ = 50.0, imu_tf_timeout_s_ = 2.0;
  std::string baro_topic_ = "altitude/baro";
  // Take-off altitude above MSL (NaN: unknown) and the geoid separation that makes it
  // ellipsoidal: ~geoid_separation_m, else gps/geoid_separation (NaN: none yet).
  double takeoff_altitude_msl_m_ = std::numeric_limits<double>::quiet_NaN();
  double geoid_separation_m_ = std::numeric_limits<double>::quiet_NaN();
  std::string geoid_source_ = "none yet";
  bool takeoff_applied_ = false;

  bool mounting_known_ = false;
  std::string imu_frame_id_;        // imu/data_raw's frame (the filter's IMU frame)
  std::string mag_frame_cached_;    // the frame imu_from_mag_ was looked up for
  navigation::Quat imu_from_mag_ = navigation::Quat::Identity();
  uint64_t mag_no_transform_ = 0;   // readings dropped: no tf from their frame
  double last_baro_t_s_ = -1.0, last_mag_t_s_ = -1.0;  // stamps of the last inputs (< 0: none yet)
  ros::WallTime first_imu_wall_;
  bool seen_imu_ = false;
  ros::Time last_publish_stamp_;
  ros::Time last_ros_now_;
  double naive_start_t_s_ = -1.0;

  ros::Subscriber imu_sub_, mag_sub_, fix_sub_, vel_sub_, alt_sub_, geoid_sub_;
  ros::Publisher odom_pub_, naive_pub_, fix_pub_, tf_pub_, accel_pub_;
  std::uint64_t accel_published_ = 0, accel_not_finite_ = 0;
  ros::ServiceServer reset_srv_;

  ros::ServiceServer set_pose_srv_, set_datum_srv_;
  ros::Subscriber set_pose_sub_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<NavigationConfig>> reconfigure_server_;
  std::uint64_t control_accepted_ = 0, control_refused_ = 0;
  std::string control_last_;  // the last request's answer

  ros::Publisher attitude_pub_;  // imu/data_nav
  bool offer_attitude_ = true;   // ~publish_aided_attitude, unless it would feed back
  AttitudeOfferGate offer_gate_;
  bool offering_ = false;
  std::uint64_t attitude_offers_ = 0;
  tf2_ros::Buffer tf_buffer_;
  // Without a thread of its own: /tf and /tf_static arrive through the node's callback
  // queue like every other message (tf2_ros's dedicated thread polls its queue every
  // 10 ms and wakes for every /tf message: in imu_stack that was ~15 % of the CPU).
  // Lookups never wait, so serving them on the node's one thread cannot block.
  tf2_ros::TransformListener tf_listener_;
  diagnostic_updater::Updater diagnostics_;
};

}  // namespace imu_fusion
