// The driver node's ROS wiring: serial port with reconnect, frame decoding, calibration
// and stamping (all from the ROS-free core), publishing on REP 145 topics, diagnostics
// and the command services. The math lives in the core; this class only moves data.
#pragma once

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

#include "imu_stack_msgs/Gather.h"
#include "imu_stack_msgs/NmeaSentence.h"
#include "imu_stack_msgs/RawSample.h"
#include "imu_stack_msgs/SendFrame.h"
#include "imu_board_driver/board_estimate.h"
#include "imu_board_driver/calibration.h"
#include "imu_board_driver/command_parser.h"
#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"
#include "imu_board_driver/host_clock.h"
#include "imu_board_driver/sensor_watch.h"
#include "imu_board_driver/serial_port.h"
#include "imu_board_driver/stamp_mapper.h"

namespace imu_board {

// The stack's messages (package imu_stack_msgs) by their short names.
using imu_stack_msgs::Gather;
using imu_stack_msgs::NmeaSentence;
using imu_stack_msgs::RawSample;
using imu_stack_msgs::SendFrame;

struct DriverParams {
  std::string port = "/dev/ttyUSB0";
  int baud = 115200;
  std::string mode = "stream";           // "stream" (S1) or "poll" (R1 at poll_rate_hz)
  bool start_streaming = true;           // stream mode: send S1 on connect (false: wait for ~set_streaming)
  double poll_rate_hz = 100.0;
  std::string frame_id = "imu_link";
  std::string gps_frame_id = "gps";
  // The board's own estimate (board/*): the frame of its inertial position and velocity,
  // its world turned into ENU; UERE that sizes board/fix's covariance from its HDOP; the
  // geoid separation added to its altG until a relayed GGA sentence gives one.
  std::string board_world_frame_id = "board_world";
  double board_uere_m = 4.0;
  double board_geoid_separation_m = 0.0;
  double linear_acceleration_stddev = 0.04;  // m/s^2, ADXL345 noise at 400 Hz
  double angular_velocity_stddev = 0.007;    // rad/s, ITG-3200 noise at 400 Hz
  double magnetic_field_stddev = 3e-7;       // T, HMC5883L noise (about 3 mG)
  double pressure_stddev_pa = 3.0;           // BMP085 in standard mode
  double temperature_stddev_degc = 0.5;
  double reconnect_max_interval_s = 1.0;     // back-off cap between reopen attempts
  double no_data_timeout_s = 1.0;            // connected but silent for this long: warn
  // A sensor whose readings stop: WARN after this much silence, ERROR after the second
  // (accelerometer/gyroscope, magnetometer, barometer; the GPS, about 1 Hz, has its own).
  double sensor_warn_after_s = 0.5;
  double sensor_error_after_s = 4.0;
  double gps_warn_after_s = 3.0;
  double gps_error_after_s = 10.0;
  bool send_checksum = false;                // append *HH to the commands we send
  // SCHED_FIFO priority (1..99) of the reader thread, 0: the normal scheduler. With
  // imu_stack the whole estimation chain runs on that thread.
  int realtime_priority = 0;
};

class BoardDriverRos {
 public:
  // after_read, when given, runs on the reader thread after every read of the port
  // (frames or a timeout, at least every 100 ms, and every 20 ms while the port is
  // closed). The single-process imu_stack serves the estimators' callback queue there,
  // so that a sample is decoded, published and fused on one thread without a hand-off.
  BoardDriverRos(ros::NodeHandle nh, ros::NodeHandle pnh, std::function<void()> after_read = {});
  ~BoardDriverRos();

 private:
  // --- reader thread -------------------------------------------------------------
  void readLoop();
  void raiseReaderPriority();
  bool openPort();
  void onConnected();
  void handleFrame(const Frame& frame, double host_time_s);
  void handleData(const DataFields& fields, double host_time_s);
  ros::Time stampFor(const DataFields& fields, double host_time_s);
  void publishEstimate(const DataFields& fields, const ros::Time& stamp);
  void checkHostClock();

  // --- commands ------------------------------------------------------------------
  bool sendCommand(const Command& command, std::string& sent_or_error);
  bool onSendFrame(SendFrame::Request& req, SendFrame::Response& res);
  bool onGather(Gather::Request& req, Gather::Response& res);
  bool onSetStreaming(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);

  // --- diagnostics ---------------------------------------------------------------
  void diagnoseConnection(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagnoseCounters(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void diagnoseSensor(diagnostic_updater::DiagnosticStatusWrapper& stat, int sensor);
  void diagnoseEstimate(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void updateDiagnostics();

  void loadParameters();

  ros::NodeHandle nh_, pnh_;
  DriverParams params_;
  BoardCalibration calibration_;

  ros::Publisher imu_pub_, mag_pub_, pressure_pub_, temperature_pub_, nmea_pub_,
      board_imu_pub_, raw_pub_;
  // The board's estimate: attitude, Euler (filtered, raw), altitude, fix, position,
  // velocity, position increments.
  ros::Publisher board_attitude_pub_, board_euler_pub_, board_euler_raw_pub_, board_altitude_pub_,
      board_fix_pub_, board_position_pub_, board_velocity_pub_, board_increment_pub_;
  ros::Publisher frames_pub_;  // every decoded frame as text, while someone subscribes
  ros::ServiceServer send_frame_srv_, gather_srv_, streaming_srv_;
  diagnostic_updater::Updater diagnostics_;
  ros::SteadyTimer diagnostics_timer_;

  // Serial port and everything the reader thread owns.
  SerialPort port_;                  // safe for the reader and the service threads
  std::mutex write_mutex_;           // one command frame at a time
  FrameDecoder decoder_;
  StampMapper stamp_mapper_;
  std::vector<Frame> frames_;
  DataFields fields_;
  // The board reports temperature (0.1 degC) more rarely than pressure: the last one
  // compensates the pressure of frames that carry only p.
  double last_temperature_degc_ = NAN;
  // Steps of the host's wall clock: the stamp mapper starts over (host_clock.h).
  WallClockStepDetector clock_steps_;
  double read_steady_s_ = 0;  // monotonic time of the read being handled
  // Board-clock stamp of the last D frame, for the G frames that follow it.
  ros::Time last_data_stamp_;
  double last_data_host_s_ = 0;
  bool have_data_stamp_ = false;
  // Geoid separation of the last relayed GGA sentence (NaN: none yet).
  double gga_geoid_separation_m_ = NAN;
  BoardEstimate estimate_;
  std::function<void()> after_read_;  // set before the reader starts, then only read
  std::thread reader_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> streaming_wanted_{true};
  std::atomic<bool> connected_{false};

  // Gather service: the reader thread appends here while a gather is active.
  std::mutex gather_mutex_;
  std::condition_variable gather_cv_;
  bool gathering_ = false;
  std::vector<RawSample> gathered_;
  uint32_t gather_target_ = 0;
  std::mutex gather_call_mutex_;  // one gather at a time

  // Figures for diagnostics (written by the reader, read by the diagnostics timer).
  mutable std::mutex stats_mutex_;
  DecoderCounters counters_snapshot_;
  uint64_t imu_count_ = 0, mag_count_ = 0, pressure_count_ = 0, temperature_count_ = 0,
           gps_count_ = 0, board_errors_ = 0, board_logs_ = 0, reconnects_ = 0,
           board_resets_ = 0, saturated_ = 0, incomplete_imu_ = 0;
  uint64_t last_diag_counts_[5] = {0, 0, 0, 0, 0};
  // The board's estimate: groups published and left out (board_estimate.h).
  uint64_t estimate_published_[kEstimatePartCount] = {};
  EstimateDrops estimate_drops_;
  uint64_t estimate_drops_reported_ = 0;
  double last_diag_steady_s_ = 0;
  std::string last_board_error_;
  std::string last_port_error_;
  double last_data_steady_s_ = 0;
  double drift_ppm_ = 0;
  uint64_t host_clock_steps_ = 0;
  uint64_t frames_before_clock_ = 0;  // use_sim_time, no /clock yet: not stampable
  double last_host_clock_step_s_ = 0;
  // Per sensor (kSensor*): readings' arrival, and the board's own status flags.
  enum { kSensorImu, kSensorMag, kSensorBaro, kSensorGps, kSensors };
  std::vector<SensorWatch> sensors_;
  BoardStatus board_status_;
  std::string health_signature_;  // last published per-sensor states
  double last_publish_steady_s_ = 0;
};

}  // namespace imu_board
