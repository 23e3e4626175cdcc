// AhrsRos: the thin ROS 1 shell around an OrientationFilter of the portable core.
// Subscribes imu/data_raw, imu/mag (each reading corrects when it arrives, no pairing),
// gps/vel (forward speed for the coordinated-turn compensation) and imu/data_nav (the
// navigation filter's attitude, offered while GPS-aided); publishes imu/data (the
// GPS-aided attitude while offered, else the AHRS alone: AidedAttitude), imu/data_ahrs
// (the AHRS alone, always), imu/rpy and the tf from ~fixed_frame to the sensor (or
// base_link).
// Parameters and topics: README.md, section "AHRS node".
// Input robustness (README "AHRS node", "Time, clipping, magnets"): stamps that step back
// a little or repeat are skipped, a large jump back or a forward gap re-aligns the
// filter; the first output after every (re)start is the accelerometer + magnetometer
// alignment; clipped accelerometer samples and disturbed magnetometer readings are kept
// from the filter (the gyro carries the orientation); all of it counted on /diagnostics.
#pragma once

#include <deque>
#include <memory>
#include <boost/make_shared.hpp>
#include <boost/thread/recursive_mutex.hpp>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/buffer.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/transform_listener.h>

#include "imu_fusion/OrientationConfig.h"
#include "imu_fusion/aided_attitude.h"
#include "imu_fusion/orientation/input_gate.h"
#include "imu_fusion/orientation/mag_field_monitor.h"
#include "imu_fusion/orientation/orientation_filter.h"

namespace imu_fusion {

class AhrsRos {
 public:
  AhrsRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  enum class World { kEnu, kNed, kNwu };

  void imuCallback(const sensor_msgs::Imu::ConstPtr& msg);
  void magCallback(const sensor_msgs::MagneticField::ConstPtr& msg);
  // A reading in `mag_frame` rotated into the IMU's frame (the static tf, looked up once
  // per pair of frames); false when that transform is not known: the reading is dropped.
  bool magIntoImuFrame(const std::string& mag_frame, double* m);
  void velCallback(const geometry_msgs::TwistStamped::ConstPtr& msg);
  // imu/data_nav: checked, then offered against the AHRS's orientation of its stamp
  // (kept until the AHRS has processed that stamp when it arrives first).
  void navCallback(const sensor_msgs::Imu::ConstPtr& msg);
  void offerAided(const sensor_msgs::Imu& msg);
  // The AHRS's orientation at ts from history_ (interpolated), false when outside it.
  bool ahrsOrientationAt(const ros::Time& ts, orientation::Quat<double>* q) const;
  void reconfigure(OrientationConfig& config, uint32_t level);
  void applyConfig(const OrientationConfig& config);
  void acceptFormerParameterForms();
  // Forget the filter state; the next valid sample starts a new alignment. `why` is
  // logged once (a reset is an event, not a stream). Pending magnetometer readings
  // within time_jump_back_s of `stamp` are kept (they belong to the new time line).
  void resetFilter(const std::string& why, const ros::Time& stamp);
  // Gate + apply one magnetometer reading (already in the sensor frame of the latest
  // IMU sample): validity, norm against the learned field, the core's MagFieldMonitor.
  void applyMag(const double* m, const ros::Time& stamp);
  // A reading stamped at ts: rotated from the orientation at ts into the latest one
  // (history_); false when ts lies before the history (stale).
  bool carryMagToNow(const double* m, const ros::Time& ts, double* out) const;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  // The filter's orientation (magnetic ENU) in true ENU: declination and yaw offset applied.
  orientation::Quat<double> trueEnu(const orientation::Quat<double>& q_filter) const;
  // An ENU orientation / covariance about the ENU axes in the output world frame.
  orientation::Quat<double> toWorld(const orientation::Quat<double>& q_enu) const;
  Eigen::Matrix3d covarianceToWorld(const Eigen::Matrix3d& P_enu) const;
  // The AHRS alone's covariance about the ENU axes: diag(tilt^2, tilt^2, heading^2).
  Eigen::Matrix3d ahrsCovariance() const;
  void publish(const sensor_msgs::Imu& in, const orientation::Vec3<double>& gyr);

  ros::NodeHandle nh_, pnh_;
  ros::Subscriber imu_sub_, mag_sub_, vel_sub_, nav_sub_;
  ros::Publisher imu_pub_, rpy_pub_, ahrs_pub_;
  tf2_ros::Buffer tf_buffer_;
  // Without a thread of its own: /tf and /tf_static arrive through the node's callback
  // queue like every other message (tf2_ros's dedicated thread polls its queue every
  // 10 ms and wakes for every /tf message: in imu_stack that was ~15 % of the CPU).
  // Lookups never wait, so serving them on the node's one thread cannot block.
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher tf_pub_;  // /tf (tf2_msgs/TFMessage), when ~publish_tf
  std::unique_ptr<dynamic_reconfigure::Server<OrientationConfig>> reconfigure_server_;

  boost::recursive_mutex mutex_;  // callbacks vs dynamic_reconfigure
  std::unique_ptr<orientation::OrientationFilter> filter_;
  OrientationConfig config_;
  bool have_config_ = false;

  std::string fixed_frame_, base_frame_;
  bool publish_tf_ = true;
  bool use_mag_ = true;
  bool use_gps_speed_ = true;  // subscribe gps/vel for the forward speed
  World world_ = World::kEnu;
  double declination_rad_ = 0, yaw_offset_rad_ = 0;
  double orientation_stddev_ = 0;  // > 0: fixed covariance instead of the filter's

  // GPS-aided attitude on imu/data (README "GPS-aided attitude"). false: imu/data is the
  // AHRS alone, imu/data_nav not subscribed.
  bool aided_attitude_ = true;
  AidedAttitude aided_;
  sensor_msgs::Imu::ConstPtr pending_nav_;  // stamped after the last processed IMU sample
  double last_correction_rad_ = 0;  // imu/data vs the AHRS alone, last published
  bool aided_blending_ = false;
  struct AidedCounters {
    unsigned long accepted = 0, invalid = 0, out_of_order = 0, stale = 0;
  } count_aided_;
  ros::Time last_stamp_;
  bool started_ = false;  // the filter is initialised (from a valid accelerometer sample)
  // After (re)start the filter runs but nothing is published until its heading has been
  // aligned from an accepted magnetometer reading, or align_mag_wait_s of stamps passed
  // without one (then tilt-only: yaw 0, heading variance pi^2).
  bool aligned_ = false;
  bool heading_from_mag_ = false;  // since the last (re)start
  ros::Time align_start_;
  // Tilt uncertainty of the single-sample alignment (accelerometer noise and its
  // departure from g), a floor under the filter's tilt std for kAlignFloorS.
  double align_tilt_std_rad_ = 0, align_tan_dip_ = 0;

  // Parameters of the input checks (README "AHRS node").
  orientation::GateParams<double> step_policy_;  // the filter's time_jump_back_s, max_dt_s
  double accel_clip_mps2_ = 150.0;  // any axis at or above: clipped (0 disables)
  double mag_reject_ratio_ = 2.0;   // |m| beyond ratio x / ref: always rejected (0 disables)
  double mag_expected_norm_ = 0.0;  // > 0: the reference norm instead of the learned one
  double align_mag_wait_s_ = 0.25;  // stamps to wait for a magnetometer at (re)start
  // The node's own copy of the core's field monitor (mag_field_monitor.h), with the filter's
  // mag_* parameters: the filter interface does not say when it rejects, so the node
  // decides, counts and reports, and passes only accepted readings on. Survives resets
  // (the field belongs to the place, not to the time line).
  orientation::MagFieldMonitor<double> mag_monitor_;
  orientation::MagRejectParams<double> mag_params_;
  // The IMU's frame (imu/data_raw's frame_id) and the magnetometer's mounting in it.
  std::string imu_frame_;
  std::string mount_imu_frame_, mount_mag_frame_;  // the pair mount_ belongs to
  bool have_mount_ = false;
  tf2::Quaternion mount_;  // imu <- mag
  ros::Time last_mag_stamp_;
  bool have_mag_stamp_ = false;
  double last_gyr_rate_rad_s_ = 0;
  double last_mag_ratio_ = 0;  // |m| / reference of the latest reading

  // Counters (diagnostics).
  struct Counters {
    unsigned long imu = 0, published = 0, imu_non_finite = 0, accel_invalid = 0, accel_clipped = 0;
    unsigned long out_of_order = 0, duplicate = 0, resets_time_jump = 0, resets_gap = 0;
    unsigned long mag_accepted = 0, mag_disturbed = 0, mag_invalid = 0, mag_stale = 0;
    unsigned long mag_no_transform = 0, mag_tf_lookups = 0;
    unsigned long align_mag = 0, align_tilt_only = 0;
  } count_;
  ros::WallTime last_imu_wall_, last_clip_wall_, last_mag_reject_wall_, last_mag_no_tf_wall_;
  ros::WallTime last_mag_wall_;  // the last imu/mag message (any content): a silent magnetometer
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diag_timer_;
  // A magnetometer reading stamped after the last processed IMU sample (it overtook the
  // IMU message on another connection) waits for that IMU sample, so the order of the
  // corrections follows the stamps, not the transport; at most one sample period late.
  struct PendingMag {
    ros::Time stamp;
    double m[3];        // in `frame`, rotated into the IMU's when applied
    std::string frame;
  };
  std::deque<PendingMag> pending_mag_;  // bounded (kMaxPendingMag), oldest first
  static constexpr double kAlignFloorS = 1.0;
  // Recent (stamp, orientation) after each IMU sample: a magnetometer reading that
  // arrives after later IMU samples is rotated into the sensor frame of now before it
  // corrects (the sensor has turned since it was measured).
  std::deque<std::pair<ros::Time, orientation::Quat<double>>> history_;
};

}  // namespace imu_fusion
