// AhrsRos: the thin ROS 1 shell around an OrientationFilter of the portable core.
// Subscribes imu/data_raw, imu/mag (each reading corrects when it arrives, no pairing)
// and gps/vel (forward speed for the coordinated-turn compensation); publishes
// imu/data, imu/rpy and the tf from ~fixed_frame to the sensor (or base_link).
// Parameters and topics: README.md, section "AHRS node".
#pragma once

#include <deque>
#include <memory>
#include <boost/thread/recursive_mutex.hpp>
#include <string>

#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "imu_fusion/OrientationConfig.h"
#include "imu_fusion/orientation/orientation_filter.h"

namespace imu_fusion {

class AhrsRos {
 public:
  AhrsRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  enum class World { kEnu, kNed, kNwu };

  void imuCallback(const sensor_msgs::Imu::ConstPtr& msg);
  void magCallback(const sensor_msgs::MagneticField::ConstPtr& msg);
  void velCallback(const geometry_msgs::TwistStamped::ConstPtr& msg);
  void reconfigure(OrientationConfig& config, uint32_t level);
  void applyConfig(const OrientationConfig& config);
  void resetFilter(const std::string& why);
  // Orientation of the sensor (FLU) in the output world frame, with declination and
  // yaw offset applied.
  orientation::Quat<double> outputOrientation() const;
  void publish(const sensor_msgs::Imu& in, const orientation::Vec3<double>& gyr);

  ros::NodeHandle nh_, pnh_;
  ros::Subscriber imu_sub_, mag_sub_, vel_sub_;
  ros::Publisher imu_pub_, rpy_pub_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::unique_ptr<dynamic_reconfigure::Server<OrientationConfig>> reconfigure_server_;

  boost::recursive_mutex mutex_;  // callbacks vs dynamic_reconfigure
  std::unique_ptr<orientation::OrientationFilter> filter_;
  OrientationConfig config_;
  bool have_config_ = false;

  std::string fixed_frame_, base_frame_;
  bool publish_tf_ = true;
  bool use_mag_ = true;
  World world_ = World::kEnu;
  double declination_rad_ = 0, yaw_offset_rad_ = 0;
  double orientation_stddev_ = 0;  // > 0: fixed covariance instead of the filter's
  ros::Time last_stamp_;
  bool started_ = false;
  // A magnetometer reading stamped after the last processed IMU sample (it overtook the
  // IMU message on another connection) waits for that IMU sample, so the order of the
  // corrections follows the stamps, not the transport; at most one sample period late.
  struct PendingMag {
    ros::Time stamp;
    double m[3];
  };
  std::deque<PendingMag> pending_mag_;  // bounded (kMaxPendingMag), oldest first
  // Recent (stamp, orientation) after each IMU sample: a magnetometer reading that
  // arrives after later IMU samples is rotated into the sensor frame of now before it
  // corrects (the sensor has turned since it was measured).
  std::deque<std::pair<ros::Time, orientation::Quat<double>>> history_;
};

}  // namespace imu_fusion
