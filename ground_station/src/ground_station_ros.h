// The ground station node's ROS wiring: subscriptions fill a State under a mutex (the
// callbacks never touch the network), the server thread encodes snapshots; commands and
// recordings run on a worker thread of their own (a service call can take a while).
#pragma once
#include <ros/ros.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <imu_stack_msgs/Altitude.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <imu_stack_msgs/NmeaSentence.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_msgs/String.h>

#include <map>

#include "gps_nmea_bridge/sentence_parser.h"
#include "ground_station/recorder.h"
#include "ground_station/server.h"
#include "ground_station/state.h"

namespace ground_station {

class GroundStationRos {
 public:
  GroundStationRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~GroundStationRos();
  bool start();
  void stop();

 private:
  void onImu(const sensor_msgs::Imu::ConstPtr& m);
  void onImuRaw(const sensor_msgs::Imu::ConstPtr& m);
  void onMag(const sensor_msgs::MagneticField::ConstPtr& m);
  void onFix(const sensor_msgs::NavSatFix::ConstPtr& m);
  void onVel(const geometry_msgs::TwistStamped::ConstPtr& m);
  void onNmea(const imu_stack_msgs::NmeaSentence::ConstPtr& m);
  void onOdometry(const nav_msgs::Odometry::ConstPtr& m);
  void onAltitude(const imu_stack_msgs::Altitude::ConstPtr& m);
  void onBaroAltitude(const imu_stack_msgs::Altitude::ConstPtr& m);
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m);
  // The board's own estimate (the driver's board/*) and its frames.
  void onBoardAttitude(const geometry_msgs::QuaternionStamped::ConstPtr& m);
  void onBoardEulerRaw(const geometry_msgs::Vector3Stamped::ConstPtr& m);
  void onBoardAltitude(const geometry_msgs::PointStamped::ConstPtr& m);
  void onBoardFix(const sensor_msgs::NavSatFix::ConstPtr& m);
  void onBoardVelocity(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m);
  void onBoardFrame(const std_msgs::String::ConstPtr& m);
  void touchBoard(const ros::Time& stamp);  // under mutex_
  void onRosout(const rosgraph_msgs::Log::ConstPtr& m);
  void onCheckRecorder(const ros::WallTimerEvent&);
  void stopRecordingFor(const std::string& why);  // a limit was reached: stop, tell the clients
  void onLookUpDriverLogName(const ros::WallTimerEvent&);
  void touch(const ros::Time& stamp);  // under mutex_
  void setRecording(bool on, const std::string& file);

  std::string snapshot();
  void command(const std::string& frame, Server::CommandDone done);
  void record(bool on, Server::RecordDone done);
  bool post(std::function<void()> job);
  void workerLoop();

  ros::NodeHandle nh_, pnh_;
  // parameters (README)
  std::string bind_address_, www_root_, allowed_origins_, driver_ns_, driver_name_, driver_log_name_, record_dir_, rosout_topic_;
  bool driver_log_name_fixed_ = false;  // ~driver_log_name given
  int port_ = 8080, max_clients_ = 8, max_connections_per_address_ = 16;
  bool allow_commands_ = false, allow_record_ = false;
  RecordLimits record_limits_;
  std::atomic<bool> limit_stop_posted_{false};
  double declination_rad_ = 0.0, service_timeout_s_ = 2.0, console_rate_limit_hz_ = 50.0;
  double frame_rate_limit_hz_ = 20.0;
  std::vector<std::string> record_topics_;

  std::mutex mutex_;  // guards state_, nmea_, gps origin, console bucket
  State state_;
  gps_nmea::SentenceParser nmea_;
  bool have_rmc_ = false;
  std::optional<std::array<double, 3>> gps_origin_;
  double console_tokens_ = 0.0;
  ros::WallTime console_last_;
  uint64_t console_suppressed_ = 0;
  // The frame console: a token bucket per frame code, so that 400 Hz D frames do not
  // crowd out G, E and L; and the request (R1..R3) whose answer is awaited, until when.
  struct FrameBucket {
    double tokens = 0.0;
    ros::WallTime last;
  };
  std::map<char, FrameBucket> frame_buckets_;
  uint64_t frames_suppressed_ = 0;
  int pending_request_ = 0;
  ros::WallTime pending_until_;

  std::vector<ros::Subscriber> subs_;
  ros::WallTimer recorder_timer_, driver_name_timer_;
  std::unique_ptr<Server> server_;

  // worker: commands and recorder start/stop
  std::mutex work_mutex_;
  std::condition_variable work_cv_;
  std::deque<std::function<void()>> work_;
  bool work_stop_ = false;
  std::thread worker_;
  Recorder recorder_;  // touched by the worker thread (and by onCheckRecorder under recorder_mutex_)
  std::mutex recorder_mutex_;
};

}  // namespace ground_station
