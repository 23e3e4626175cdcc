// The ROS side of gps_nmea_bridge: NMEA in (topic or serial port), NavSatFix, velocity,
// time reference and diagnostics out. All decoding lives in the ROS-free library.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <diagnostic_updater/diagnostic_updater.h>
#include <imu_stack_msgs/NmeaSentence.h>
#include <ros/ros.h>

#include "gps_nmea_bridge/geoid_separation.h"
#include "gps_nmea_bridge/navsat_conversion.h"
#include "gps_nmea_bridge/nmea_stream.h"

namespace GeographicLib { class Geoid; }

namespace gps_nmea {

class GpsBridgeRos {
 public:
  GpsBridgeRos(ros::NodeHandle& nh, ros::NodeHandle& pnh);
  ~GpsBridgeRos();

 private:
  void on_sentence(const imu_stack_msgs::NmeaSentence::ConstPtr& msg);
  void serial_loop();
  void on_fix(const Fix& fix);
  void on_quiet_timer(const ros::TimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void warn_about_damage();

  // Parameters (README.md).
  std::string frame_id_;
  std::string port_;
  int baud_ = 9600;
  bool use_gnss_time_ = false;
  double epoch_timeout_s_ = 0.3;
  double fix_timeout_s_ = 2.0;
  ConversionConfig conversion_;
  MotionConfig motion_;

  ros::Subscriber sentence_sub_;
  ros::Publisher fix_pub_, vel_pub_, time_pub_, geoid_pub_;
  ros::Publisher vel_cov_pub_, heading_pub_, course_pub_;
  ros::Timer quiet_timer_, diag_timer_;
  diagnostic_updater::Updater updater_;

  std::mutex mutex_;  // guards everything below (topic callback, serial thread, timers)
  NmeaStream stream_;
  ros::Time last_sentence_time_;
  ros::Time last_position_time_;
  std::optional<Fix> last_fix_;
  std::unique_ptr<GeographicLib::Geoid> geoid_;
  GeoidSeparationTracker geoid_tracker_;  // receiver's, else its last, else the model's
  GeoidSeparation last_geoid_;            // of the last fix with a position (diagnostics)
  GeoidSource last_geoid_source_ = GeoidSource::kNone;
  bool warned_msl_ = false;
  uint64_t fixes_published_ = 0;
  uint64_t headings_published_ = 0, courses_published_ = 0, courses_below_speed_ = 0;
  uint64_t port_reopens_ = 0;
  std::string port_state_;
  uint64_t damaged_reported_ = 0;  // bad + malformed + truncated + over-long, last warned

  std::atomic<bool> stop_{false};
  std::thread serial_thread_;
};

}  // namespace gps_nmea
