#include "imu_board_driver/board_driver_ros.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <boost/make_shared.hpp>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Temperature.h>
#include <std_msgs/String.h>

#include "imu_stack_msgs/NmeaSentence.h"

namespace imu_board {
namespace {

// Raw counts at or beyond these are clipped by the sensor (full-scale limits).
constexpr double kAccelClipCounts = 4095;   // ADXL345 +-16 g at 3.9 mg/LSB
constexpr double kGyroClipCounts = 28750;   // ITG-3200 +-2000 deg/s at 14.375 LSB/(deg/s)

void setDiagonal(boost::array<double, 9>& covariance, double stddev) {
  covariance.fill(0.0);
  const double variance = stddev * stddev;
  covariance[0] = covariance[4] = covariance[8] = variance;
}

void markNotProvided(boost::array<double, 9>& covariance) {
  covariance.fill(0.0);
  covariance[0] = -1.0;
}

bool getThree(const DataFields& f, FieldId a, FieldId b, FieldId c, double out[3]) {
  if (!f.has(a) || !f.has(b) || !f.has(c)) return false;
  out[0] = f.get(a);
  out[1] = f.get(b);
  out[2] = f.get(c);
  return true;
}

const char* const kSensorNames[] = {"accelerometer/gyroscope", "magnetometer", "barometer", "GPS"};


}  // namespace

// Diagnostics statuses are named "<node>: <task>" after the private namespace, i.e. the
// node name also in a nodelet manager (diagnostic_updater would take the process's node
// name, the manager's). The same in the other nodes of the stack.
BoardDriverRos::BoardDriverRos(ros::NodeHandle nh, ros::NodeHandle pnh,
                               std::function<void()> after_read)
    : nh_(nh), pnh_(pnh), diagnostics_(nh, pnh, pnh.getNamespace()),
      after_read_(std::move(after_read)) {
  loadParameters();

  // Publisher queues hold about a second of each stream: a subscriber that stalls for a
  // moment (a loaded companion computer, a 4 kHz board) catches up instead of losing
  // samples, which roscpp would drop silently from a full queue.
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data_raw", 4000);
  mag_pub_ = nh_.advertise<sensor_msgs::MagneticField>("imu/mag", 1000);
  pressure_pub_ = nh_.advertise<sensor_msgs::FluidPressure>("pressure", 200);
  temperature_pub_ = nh_.advertise<sensor_msgs::Temperature>("temperature", 200);
  nmea_pub_ = nh_.advertise<NmeaSentence>("gps/nmea_sentence", 100);
  board_imu_pub_ = nh_.advertise<sensor_msgs::Imu>("board/imu", 400);
  raw_pub_ = nh_.advertise<RawSample>("board/raw", 4000);
  board_attitude_pub_ = nh_.advertise<geometry_msgs::QuaternionStamped>("board/attitude", 400);
  board_euler_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("board/euler", 400);
  board_euler_raw_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("board/euler_raw", 400);
  board_altitude_pub_ = nh_.advertise<geometry_msgs::PointStamped>("board/altitude", 400);
  board_fix_pub_ = nh_.advertise<sensor_msgs::NavSatFix>("board/fix", 100);
  board_position_pub_ = nh_.advertise<geometry_msgs::PointStamped>("board/position", 400);
  board_velocity_pub_ = nh_.advertise<geometry_msgs::TwistWithCovarianceStamped>("board/velocity", 400);
  board_increment_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("board/position_increment", 400);
  frames_pub_ = nh_.advertise<std_msgs::String>("board/frames", 1000);

  send_frame_srv_ = pnh_.advertiseService("send_frame", &BoardDriverRos::onSendFrame, this);
  gather_srv_ = pnh_.advertiseService("gather", &BoardDriverRos::onGather, this);
  streaming_srv_ = pnh_.advertiseService("set_streaming", &BoardDriverRos::onSetStreaming, this);

  // The node name this process's /rosout lines carry (the nodelet manager's when the
  // driver is a nodelet), so that a log reader (the ground station) can pick ours.
  pnh_.setParam("log_node_name", ros::this_node::getName());

  diagnostics_.setHardwareID("imu_board@" + params_.port);
  diagnostics_.add("connection", this, &BoardDriverRos::diagnoseConnection);
  diagnostics_.add("frames", this, &BoardDriverRos::diagnoseCounters);
  diagnostics_.add("board estimate", this, &BoardDriverRos::diagnoseEstimate);
  sensors_.assign(kSensors, SensorWatch(params_.sensor_warn_after_s, params_.sensor_error_after_s));
  sensors_[kSensorGps] = SensorWatch(params_.gps_warn_after_s, params_.gps_error_after_s);
  for (int i = 0; i < kSensors; ++i) {
    diagnostics_.add(kSensorNames[i], [this, i](diagnostic_updater::DiagnosticStatusWrapper& stat) {
      diagnoseSensor(stat, i);
    });
  }
  last_diag_steady_s_ = steadyNowS();
  // Checked four times a second, published at once when a sensor's state changes, so
  // that a silent sensor shows within a second (diagnostic_updater alone publishes
  // every ~diagnostic_period, 1 s).
  diagnostics_timer_ = nh_.createSteadyTimer(ros::WallDuration(0.25),
                                             [this](const ros::SteadyTimerEvent&) { updateDiagnostics(); });

  // false: a recorder or a test can subscribe everywhere first, then ~set_streaming true
  // starts the board, so that the bag holds the flight from its first sample.
  streaming_wanted_ = (params_.mode == "stream") && params_.start_streaming;
  reader_ = std::thread(&BoardDriverRos::readLoop, this);
}

BoardDriverRos::~BoardDriverRos() {
  stop_ = true;
  gather_cv_.notify_all();
  if (reader_.joinable()) reader_.join();
  if (port_.isOpen() && params_.mode == "stream") {
    std::string ignored;
    sendCommand(Command{'S', 0}, ignored);  // leave the board quiet, as we found it
  }
}

void BoardDriverRos::loadParameters() {
  pnh_.param("port", params_.port, params_.port);
  pnh_.param("baud", params_.baud, params_.baud);
  pnh_.param("mode", params_.mode, params_.mode);
  pnh_.param("poll_rate_hz", params_.poll_rate_hz, params_.poll_rate_hz);
  pnh_.param("start_streaming", params_.start_streaming, params_.start_streaming);
  pnh_.param("frame_id", params_.frame_id, params_.frame_id);
  pnh_.param("gps_frame_id", params_.gps_frame_id, params_.gps_frame_id);
  pnh_.param("board_world_frame_id", params_.board_world_frame_id, params_.board_world_frame_id);
  pnh_.param("board_uere_m", params_.board_uere_m, params_.board_uere_m);
  pnh_.param("board_geoid_separation_m", params_.board_geoid_separation_m,
             params_.board_geoid_separation_m);
  if (!(params_.board_uere_m > 0.0 && params_.board_uere_m <= 100.0)) {
    ROS_ERROR("~board_uere_m must be in (0, 100] m, not %g; using 4", params_.board_uere_m);
    params_.board_uere_m = 4.0;
  }
  if (!(std::fabs(params_.board_geoid_separation_m) <= 200.0)) {
    ROS_ERROR("~board_geoid_separation_m must be within +-200 m, not %g; using 0",
              params_.board_geoid_separation_m);
    params_.board_geoid_separation_m = 0.0;
  }
  pnh_.param("linear_acceleration_stddev", params_.linear_acceleration_stddev,
             params_.linear_acceleration_stddev);
  pnh_.param("angular_velocity_stddev", params_.angular_velocity_stddev,
             params_.angular_velocity_stddev);
  pnh_.param("magnetic_field_stddev", params_.magnetic_field_stddev,
             params_.magnetic_field_stddev);
  pnh_.param("pressure_stddev_pa", params_.pressure_stddev_pa, params_.pressure_stddev_pa);
  pnh_.param("temperature_stddev_degc", params_.temperature_stddev_degc,
             params_.temperature_stddev_degc);
  pnh_.param("reconnect_max_interval_s", params_.reconnect_max_interval_s,
             params_.reconnect_max_interval_s);
  pnh_.param("no_data_timeout_s", params_.no_data_timeout_s, params_.no_data_timeout_s);
  pnh_.param("sensor_warn_after_s", params_.sensor_warn_after_s, params_.sensor_warn_after_s);
  pnh_.param("sensor_error_after_s", params_.sensor_error_after_s, params_.sensor_error_after_s);
  pnh_.param("gps_warn_after_s", params_.gps_warn_after_s, params_.gps_warn_after_s);
  pnh_.param("gps_error_after_s", params_.gps_error_after_s, params_.gps_error_after_s);
  auto checkSilence = [](double& warn, double& error, double warn_default, double error_default,
                         const char* what) {
    if (!(warn > 0.0 && error > warn && std::isfinite(error))) {
      ROS_ERROR("~%s_warn_after_s / ~%s_error_after_s must satisfy 0 < warn < error (got %g, %g); "
                "using %g, %g", what, what, warn, error, warn_default, error_default);
      warn = warn_default;
      error = error_default;
    }
  };
  checkSilence(params_.sensor_warn_after_s, params_.sensor_error_after_s, 0.5, 4.0, "sensor");
  checkSilence(params_.gps_warn_after_s, params_.gps_error_after_s, 3.0, 10.0, "gps");
  pnh_.param("send_checksum", params_.send_checksum, params_.send_checksum);
  pnh_.param("realtime_priority", params_.realtime_priority, params_.realtime_priority);
  if (params_.realtime_priority < 0 || params_.realtime_priority > 99) {
    ROS_ERROR("~realtime_priority must be 0 (normal scheduling) or 1..99 (SCHED_FIFO), not %d; using 0",
              params_.realtime_priority);
    params_.realtime_priority = 0;
  }

  if (params_.mode != "stream" && params_.mode != "poll") {
    ROS_ERROR("~mode must be 'stream' or 'poll', not '%s'; using 'stream'", params_.mode.c_str());
    params_.mode = "stream";
  }
  if (!(params_.poll_rate_hz > 0.0 && params_.poll_rate_hz <= 1000.0)) {
    ROS_ERROR("~poll_rate_hz must be in (0, 1000], not %g; using 100", params_.poll_rate_hz);
    params_.poll_rate_hz = 100.0;
  }
  if (!SerialPort::isSupportedBaud(params_.baud)) {
    ROS_ERROR("~baud %d is not a standard rate; using 115200", params_.baud);
    params_.baud = 115200;
  }
  // The spec caps the back-off at 1 s so that a replugged cable resumes quickly.
  params_.reconnect_max_interval_s = std::min(std::max(params_.reconnect_max_interval_s, 0.05), 1.0);

  // Calibration: a YAML file (the calibration tools write it), then any
  // ~calibration/<sensor>/<key> parameters on top.
  std::string calibration_file;
  pnh_.param<std::string>("calibration_file", calibration_file, "");
  std::string error;
  if (!calibration_file.empty()) {
    if (!loadCalibrationFromYaml(calibration_file, calibration_, error)) {
      ROS_FATAL("calibration file %s: %s", calibration_file.c_str(), error.c_str());
      throw std::runtime_error("bad calibration file: " + error);
    }
    ROS_INFO("calibration loaded from %s", calibration_file.c_str());
  }
  CalibrationValues values;
  for (const CalibrationKey& key : calibrationKeys()) {
    const std::string name = std::string("calibration/") + key.key;
    if (!pnh_.hasParam(name)) continue;
    XmlRpc::XmlRpcValue v;
    pnh_.getParam(name, v);
    auto number = [](XmlRpc::XmlRpcValue& x, double& out) {
      if (x.getType() == XmlRpc::XmlRpcValue::TypeDouble) { out = static_cast<double>(x); return true; }
      if (x.getType() == XmlRpc::XmlRpcValue::TypeInt) { out = static_cast<int>(x); return true; }
      return false;
    };
    if (key.words) {
      std::vector<std::string> words;
      if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
        for (int i = 0; i < v.size(); ++i)
          if (v[i].getType() == XmlRpc::XmlRpcValue::TypeString) words.push_back(std::string(v[i]));
      }
      values.words[key.key] = words;
    } else {
      std::vector<double> numbers;
      double x = 0;
      if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
        for (int i = 0; i < v.size(); ++i)
          if (number(v[i], x)) numbers.push_back(x); else numbers.push_back(NAN);
      } else if (number(v, x)) {
        numbers.push_back(x);
      } else {
        numbers.push_back(NAN);  // rejected below with the key's name
      }
      values.numbers[key.key] = numbers;
    }
  }
  if (!loadCalibrationFromValues(values, calibration_, error)) {
    ROS_FATAL("~calibration parameters: %s", error.c_str());
    throw std::runtime_error("bad calibration parameters: " + error);
  }
}

// ----------------------------------------------------------------------------------
// Reader thread

bool BoardDriverRos::openPort() {
  std::string error;
  if (!port_.open(params_.port, params_.baud, &error)) {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (error != last_port_error_) {
      ROS_WARN("board port %s: %s (retrying)", params_.port.c_str(), error.c_str());
      last_port_error_ = error;
    }
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    last_port_error_.clear();
    last_data_steady_s_ = steadyNowS();
    for (SensorWatch& w : sensors_) w.restart(last_data_steady_s_);
  }
  decoder_.reset();
  ROS_INFO("board connected on %s at %d baud (%s mode)", params_.port.c_str(), params_.baud,
           params_.mode.c_str());
  return true;
}

void BoardDriverRos::onConnected() {
  connected_ = true;
  if (params_.mode == "stream" && streaming_wanted_) {
    std::string result;
    if (!sendCommand(Command{'S', 1}, result))
      ROS_WARN("could not start streaming: %s", result.c_str());
  }
}

// On a loaded companion computer the latency tail is the wait for a core, not the work:
// a real-time priority lets the reader (and, in imu_stack, every estimator) preempt
// ordinary processes. It needs CAP_SYS_NICE or an rtprio limit (limits.conf); without
// them the driver says so and runs as before.
void BoardDriverRos::raiseReaderPriority() {
  sched_param sp{};
  sp.sched_priority = params_.realtime_priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (err != 0)
    ROS_WARN("~realtime_priority %d: cannot switch the reader thread to SCHED_FIFO (%s); normal scheduling",
             params_.realtime_priority, std::strerror(err));
  else
    ROS_INFO("reader thread: SCHED_FIFO priority %d", params_.realtime_priority);
}

void BoardDriverRos::readLoop() {
  char buf[4096];
  double backoff_s = 0.05;
  double next_poll_s = 0;
  const double poll_period_s = 1.0 / params_.poll_rate_hz;
  bool was_connected = false;
  if (params_.realtime_priority > 0) raiseReaderPriority();

  while (!stop_ && ros::ok()) {
    // Here, between the previous pass's publishing and the next blocking read, the
    // hook's subscribers (imu_stack's estimators) take what was just published.
    if (after_read_) after_read_();
    if (!port_.isOpen()) {
      if (was_connected) {
        std::lock_guard<std::mutex> lock(stats_mutex_);
        ++reconnects_;
      }
      connected_ = false;
      if (!openPort()) {
        const double until = steadyNowS() + backoff_s;
        while (!stop_ && steadyNowS() < until) {
          ros::WallDuration(0.02).sleep();
          if (after_read_) after_read_();
        }
        checkHostClock();
        backoff_s = std::min(backoff_s * 2.0, params_.reconnect_max_interval_s);
        continue;
      }
      backoff_s = 0.05;
      was_connected = true;
      onConnected();
      next_poll_s = steadyNowS();
    }

    int timeout_ms = 100;
    if (params_.mode == "poll") {
      const double now = steadyNowS();
      if (now >= next_poll_s) {
        std::string result;
        bool gathering;
        {
          std::lock_guard<std::mutex> lock(gather_mutex_);
          gathering = gathering_;
        }
        if (!gathering && !sendCommand(Command{'R', 1}, result))
          ROS_WARN_THROTTLE(5.0, "poll request failed: %s", result.c_str());
        next_poll_s = std::max(next_poll_s + poll_period_s, now);
      }
      timeout_ms = std::max(1, static_cast<int>((next_poll_s - steadyNowS()) * 1000.0));
    }

    std::string read_error;
    const ssize_t n = port_.read(buf, sizeof(buf), timeout_ms, &read_error);
    checkHostClock();
    if (n < 0) {
      ROS_WARN("board port %s lost: %s; reconnecting", params_.port.c_str(), read_error.c_str());
      port_.close();
      std::vector<Frame> rest;
      decoder_.finish(rest);  // a partial frame at the cut is counted, not published
      continue;
    }
    if (n == 0) continue;

    const ros::Time host_now = ros::Time::now();
    const double host_time_s = host_now.toSec();
    read_steady_s_ = steadyNowS();
    frames_.clear();
    decoder_.feed(buf, static_cast<size_t>(n), frames_);
    if (host_now.isZero()) {
      // use_sim_time before the first /clock: there is no time to stamp with (a stamp
      // near 1970 would be taken for a time jump by every consumer), so the frames are
      // decoded (the decoder stays in step) and counted, not published.
      if (!frames_.empty()) {
        ROS_WARN_ONCE("use_sim_time and no /clock yet: board frames are dropped until the clock runs");
        std::lock_guard<std::mutex> lock(stats_mutex_);
        frames_before_clock_ += frames_.size();
      }
      continue;
    }
    for (const Frame& frame : frames_) handleFrame(frame, host_time_s);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    counters_snapshot_ = decoder_.counters();
    if (!frames_.empty()) last_data_steady_s_ = read_steady_s_;
  }
  connected_ = false;
}

// A step of the wall clock (NTP, a person, a resumed VM) is not a board reset: the
// mapper starts over on the new host time instead of holding stamps above the old one.
void BoardDriverRos::checkHostClock() {
  const double step_s = clock_steps_.update(readClocks());
  if (step_s == 0) return;
  stamp_mapper_.reset();
  have_data_stamp_ = false;
  ROS_WARN("host clock stepped %s by %.3f s: board stamps re-anchored to the new host time",
           step_s < 0 ? "back" : "forward", std::fabs(step_s));
  std::lock_guard<std::mutex> lock(stats_mutex_);
  host_clock_steps_ = clock_steps_.steps();
  last_host_clock_step_s_ = step_s;
}

ros::Time BoardDriverRos::stampFor(const DataFields& fields, double host_time_s) {
  if (!fields.has(FieldId::ts)) return ros::Time(host_time_s);
  const double ts = fields.get(FieldId::ts);
  if (!(ts >= 0.0 && ts < 4294967296.0)) return ros::Time(host_time_s);
  double stamp = stamp_mapper_.map(static_cast<uint32_t>(ts), host_time_s);
  const bool restarted = stamp_mapper_.lastWasReset() && stamp_mapper_.resetCount() > 0;
  if (restarted && host_time_s < last_data_host_s_ - 0.5) {
    // Not the board: the host's receive time went back (a step that the wall/steady
    // check saw a read late or early, as libfaketime can show one): start over on the
    // new host time instead of holding stamps above the old one.
    ROS_WARN("host time went back by %.3f s between two reads: board stamps re-anchored",
             last_data_host_s_ - host_time_s);
    stamp_mapper_.reset();
    stamp = stamp_mapper_.map(static_cast<uint32_t>(ts), host_time_s);
  } else if (restarted) {
    ROS_WARN("board clock restarted (board reset or reconnect): stamps re-anchored");
    std::lock_guard<std::mutex> lock(stats_mutex_);
    board_resets_ = stamp_mapper_.resetCount();
  }
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    drift_ppm_ = stamp_mapper_.driftPpm();
  }
  last_data_stamp_ = ros::Time(std::max(stamp, 0.0));
  last_data_host_s_ = host_time_s;
  have_data_stamp_ = true;
  return last_data_stamp_;
}

void BoardDriverRos::handleFrame(const Frame& frame, double host_time_s) {
  // The frame as the board sent it (without checksum and CR LF), for a console.
  if (frames_pub_.getNumSubscribers() > 0) {
    const std_msgs::String::Ptr text = boost::make_shared<std_msgs::String>();
    text->data.reserve(frame.payload_len + 5);
    text->data += '$';
    text->data += frame.dst;
    text->data += frame.src;
    text->data += frame.code;
    text->data.append(frame.payload, frame.payload_len);
    text->data += '*';
    frames_pub_.publish(text);
  }
  switch (frame.code) {
    case 'D':
      if (decoder_.parseData(frame, fields_)) {
        if (std::memchr(frame.payload, 's', frame.payload_len)) {
          BoardStatus status = board_status_;
          if (status.parsePayload(frame.payload_view())) {
            std::lock_guard<std::mutex> lock(stats_mutex_);
            board_status_ = status;
          }
        }
        handleData(fields_, host_time_s);
      }
      break;
    case 'G': {
      // Published as a shared pointer (here and below): a subscriber in the same nodelet
      // manager gets the message itself, no serialisation (publish(const M&) always
      // serialises). Nothing is changed after publish().
      const NmeaSentence::Ptr msg_ptr = boost::make_shared<NmeaSentence>();
      NmeaSentence& msg = *msg_ptr;
      // G frames carry no ts: stamp them on the board clock of the D frame just before
      // them in the stream (at most a sample period earlier), so GPS and IMU stamps share
      // one clock. Without recent D frames (GPS only, polling) the reception time.
      const bool recent = have_data_stamp_ && host_time_s - last_data_host_s_ < 0.1;
      msg.header.stamp = recent ? last_data_stamp_ : ros::Time(host_time_s);
      msg.header.frame_id = params_.gps_frame_id;
      msg.sentence.assign(frame.payload, frame.payload_len);
      double separation_m;
      if (ggaGeoidSeparation(frame.payload_view(), separation_m) && std::fabs(separation_m) <= 200.0)
        gga_geoid_separation_m_ = separation_m;
      nmea_pub_.publish(msg_ptr);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++gps_count_;
      sensors_[kSensorGps].seen(read_steady_s_);
      break;
    }
    case 'E': {
      ROS_ERROR("board: %.*s", static_cast<int>(frame.payload_len), frame.payload);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      last_board_error_.assign(frame.payload, frame.payload_len);
      ++board_errors_;
      break;
    }
    case 'L': {
      ROS_INFO("board: %.*s", static_cast<int>(frame.payload_len), frame.payload);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++board_logs_;
      break;
    }
    default:
      break;  // the decoder admits only the codes above towards the host
  }
}

void BoardDriverRos::handleData(const DataFields& f, double host_time_s) {
  const ros::Time stamp = stampFor(f, host_time_s);
  double accel_raw[3], gyro_raw[3], mag_raw[3];
  // A value the text protocol allows but no sensor can send (a 20-digit "count" with a
  // good checksum) could calibrate to infinity: such a sensor reading is dropped.
  auto plausible = [this](bool has, const double raw[3], const char* what) {
    if (!has) return false;
    for (int i = 0; i < 3; ++i) {
      if (!(std::fabs(raw[i]) < 1e6)) {
        ROS_WARN_THROTTLE(5.0, "board sent an impossible %s count (%g): reading dropped", what, raw[i]);
        return false;
      }
    }
    return true;
  };
  const bool has_accel =
      plausible(getThree(f, FieldId::ax, FieldId::ay, FieldId::az, accel_raw), accel_raw, "accelerometer");
  const bool has_gyro =
      plausible(getThree(f, FieldId::gx, FieldId::gy, FieldId::gz, gyro_raw), gyro_raw, "gyroscope");
  const bool has_mag =
      plausible(getThree(f, FieldId::mx, FieldId::my, FieldId::mz, mag_raw), mag_raw, "magnetometer");
  const bool has_pressure = f.has(FieldId::p);
  const bool has_temperature = f.has(FieldId::t);

  if (has_accel || has_gyro) {
    const sensor_msgs::Imu::Ptr imu_ptr = boost::make_shared<sensor_msgs::Imu>();
    sensor_msgs::Imu& imu = *imu_ptr;
    imu.header.stamp = stamp;
    imu.header.frame_id = params_.frame_id;
    markNotProvided(imu.orientation_covariance);
    imu.orientation.w = 1.0;
    double si[3];
    if (has_accel) {
      calibration_.accel.apply(accel_raw, si);
      imu.linear_acceleration.x = si[0];
      imu.linear_acceleration.y = si[1];
      imu.linear_acceleration.z = si[2];
      setDiagonal(imu.linear_acceleration_covariance, params_.linear_acceleration_stddev);
    } else {
      markNotProvided(imu.linear_acceleration_covariance);
    }
    if (has_gyro) {
      calibration_.gyro.apply(gyro_raw, si);
      imu.angular_velocity.x = si[0];
      imu.angular_velocity.y = si[1];
      imu.angular_velocity.z = si[2];
      setDiagonal(imu.angular_velocity_covariance, params_.angular_velocity_stddev);
    } else {
      markNotProvided(imu.angular_velocity_covariance);
    }
    bool clipped = false;
    for (int i = 0; i < 3; ++i) {
      if (has_accel && std::fabs(accel_raw[i]) >= kAccelClipCounts) clipped = true;
      if (has_gyro && std::fabs(gyro_raw[i]) >= kGyroClipCounts) clipped = true;
    }
    if (clipped) {
      ROS_WARN_THROTTLE(5.0, "accelerometer or gyroscope at full scale: readings are clipped");
    }
    imu_pub_.publish(imu_ptr);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++imu_count_;
    sensors_[kSensorImu].seen(read_steady_s_);
    if (clipped) ++saturated_;
    if (!(has_accel && has_gyro)) ++incomplete_imu_;
  }

  if (has_mag) {
    const sensor_msgs::MagneticField::Ptr mag_ptr = boost::make_shared<sensor_msgs::MagneticField>();
    sensor_msgs::MagneticField& mag = *mag_ptr;
    mag.header.stamp = stamp;
    mag.header.frame_id = params_.frame_id;
    double si[3];
    calibration_.mag.apply(mag_raw, si);
    mag.magnetic_field.x = si[0];
    mag.magnetic_field.y = si[1];
    mag.magnetic_field.z = si[2];
    setDiagonal(mag.magnetic_field_covariance, params_.magnetic_field_stddev);
    mag_pub_.publish(mag_ptr);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++mag_count_;
    sensors_[kSensorMag].seen(read_steady_s_);
  }

  if (has_temperature) {
    last_temperature_degc_ = f.get(FieldId::t) * kBaroTemperatureDegcPerCount;
    const sensor_msgs::Temperature::Ptr t_ptr = boost::make_shared<sensor_msgs::Temperature>();
    sensor_msgs::Temperature& t = *t_ptr;
    t.header.stamp = stamp;
    t.header.frame_id = params_.frame_id;
    t.temperature = last_temperature_degc_;
    t.variance = params_.temperature_stddev_degc * params_.temperature_stddev_degc;
    temperature_pub_.publish(t_ptr);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++temperature_count_;
  }
  if (has_pressure) {
    const double p_pa = f.get(FieldId::p);
    if (p_pa > 0.0) {
      const sensor_msgs::FluidPressure::Ptr p_ptr = boost::make_shared<sensor_msgs::FluidPressure>();
      sensor_msgs::FluidPressure& p = *p_ptr;
      p.header.stamp = stamp;
      p.header.frame_id = params_.frame_id;
      p.fluid_pressure = std::isfinite(last_temperature_degc_)
                             ? calibration_.compensatePressurePa(p_pa, last_temperature_degc_)
                             : p_pa;
      p.variance = params_.pressure_stddev_pa * params_.pressure_stddev_pa;
      pressure_pub_.publish(p_ptr);
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++pressure_count_;
      sensors_[kSensorBaro].seen(read_steady_s_);
    } else {
      ROS_WARN_THROTTLE(5.0, "board sent a non-positive pressure (%g Pa): dropped", p_pa);
    }
  }

  publishEstimate(f, stamp);

  const bool want_raw = raw_pub_.getNumSubscribers() > 0;
  bool gathering;
  {
    std::lock_guard<std::mutex> lock(gather_mutex_);
    gathering = gathering_;
  }
  if (want_raw || gathering) {
    const RawSample::Ptr raw_ptr = boost::make_shared<RawSample>();
    RawSample& raw = *raw_ptr;
    raw.header.stamp = stamp;
    raw.header.frame_id = params_.frame_id;
    raw.ts_us = f.has(FieldId::ts) ? static_cast<uint32_t>(f.get(FieldId::ts)) : 0;
    raw.n = f.has(FieldId::n) ? static_cast<uint16_t>(f.get(FieldId::n)) : 0;
    raw.has_accel = has_accel;
    raw.has_gyro = has_gyro;
    raw.has_mag = has_mag;
    for (int i = 0; i < 3; ++i) {
      raw.accel_counts[i] = has_accel ? static_cast<int32_t>(accel_raw[i]) : 0;
      raw.gyro_counts[i] = has_gyro ? static_cast<int32_t>(gyro_raw[i]) : 0;
      raw.mag_counts[i] = has_mag ? static_cast<int32_t>(mag_raw[i]) : 0;
    }
    raw.has_pressure = has_pressure;
    raw.pressure_pa = has_pressure ? f.get(FieldId::p) : 0.0;
    raw.has_temperature = has_temperature;
    raw.temperature_degc = has_temperature ? f.get(FieldId::t) * kBaroTemperatureDegcPerCount : 0.0;
    if (gathering && (has_accel || has_gyro || has_mag)) {
      std::lock_guard<std::mutex> lock(gather_mutex_);
      if (gathering_ && gathered_.size() < gather_target_) {
        gathered_.push_back(raw);  // a copy, taken before the message is published
        if (gathered_.size() >= gather_target_) gather_cv_.notify_all();
      }
    }
    if (want_raw) raw_pub_.publish(raw_ptr);
  }
}

// The board's own estimate (cooked fields of a streamed frame or of an R2/R3 answer), on
// the board clock's stamp like board/imu. A group left out is counted, never published.
void BoardDriverRos::publishEstimate(const DataFields& f, const ros::Time& stamp) {
  EstimateDrops drops;
  extractBoardEstimate(f, EstimateLimits{}, estimate_, drops);
  const BoardEstimate& e = estimate_;
  if (e.valid == 0 && drops.total() == 0) return;  // a raw frame: nothing of the board's own
  uint64_t published[kEstimatePartCount] = {};
  auto vector3 = [&stamp](const std::string& frame, const double v[3]) {
    const geometry_msgs::Vector3Stamped::Ptr m = boost::make_shared<geometry_msgs::Vector3Stamped>();
    m->header.stamp = stamp;
    m->header.frame_id = frame;
    m->vector.x = v[0];
    m->vector.y = v[1];
    m->vector.z = v[2];
    return m;
  };

  // Attitude: the quaternion when the frame has one, else the filtered Euler angles;
  // each topic from the other when the frame carries only one of them.
  const bool has_q = e.has(EstimatePart::kQuaternion), has_euler = e.has(EstimatePart::kEuler);
  if (has_q || has_euler) {
    double q[4], rpy[3];
    if (has_q) std::copy(e.q_wxyz, e.q_wxyz + 4, q); else quaternionFromEuler(e.euler_rad, q);
    if (has_euler) std::copy(e.euler_rad, e.euler_rad + 3, rpy); else eulerFromQuaternion(e.q_wxyz, rpy);
    const geometry_msgs::QuaternionStamped::Ptr a = boost::make_shared<geometry_msgs::QuaternionStamped>();
    a->header.stamp = stamp;
    a->header.frame_id = params_.frame_id;
    a->quaternion.w = q[0];
    a->quaternion.x = q[1];
    a->quaternion.y = q[2];
    a->quaternion.z = q[3];
    board_attitude_pub_.publish(a);
    board_euler_pub_.publish(vector3(params_.frame_id, rpy));
    if (has_q) ++published[static_cast<int>(EstimatePart::kQuaternion)];
    if (has_euler) ++published[static_cast<int>(EstimatePart::kEuler)];
  }
  // board/imu: the board's quaternion as REP 145 orientation (no rates, no accelerations).
  if (has_q) {
    const sensor_msgs::Imu::Ptr q_ptr = boost::make_shared<sensor_msgs::Imu>();
    sensor_msgs::Imu& imu = *q_ptr;
    imu.header.stamp = stamp;
    imu.header.frame_id = params_.frame_id;
    imu.orientation.w = e.q_wxyz[0];
    imu.orientation.x = e.q_wxyz[1];
    imu.orientation.y = e.q_wxyz[2];
    imu.orientation.z = e.q_wxyz[3];
    markNotProvided(imu.angular_velocity_covariance);
    markNotProvided(imu.linear_acceleration_covariance);
    board_imu_pub_.publish(q_ptr);
  }
  if (e.has(EstimatePart::kEulerRaw)) {
    board_euler_raw_pub_.publish(vector3(params_.frame_id, e.euler_raw_rad));
    ++published[static_cast<int>(EstimatePart::kEulerRaw)];
  }

  // Barometric altitude: the height of imu_link above mean sea level in point.z.
  if (e.has(EstimatePart::kBaroAltitude)) {
    const geometry_msgs::PointStamped::Ptr a = boost::make_shared<geometry_msgs::PointStamped>();
    a->header.stamp = stamp;
    a->header.frame_id = params_.frame_id;
    a->point.z = e.baro_altitude_m;
    board_altitude_pub_.publish(a);
    ++published[static_cast<int>(EstimatePart::kBaroAltitude)];
  }

  // GPS position: altitude above the ellipsoid (MSL + geoid separation), covariance
  // from the frame's HDOP, unknown without one.
  if (e.has(EstimatePart::kFix)) {
    const sensor_msgs::NavSatFix::Ptr fix = boost::make_shared<sensor_msgs::NavSatFix>();
    fix->header.stamp = stamp;
    fix->header.frame_id = params_.gps_frame_id;
    fix->status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    fix->status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
    fix->latitude = e.lat_deg;
    fix->longitude = e.lon_deg;
    const double separation_m = std::isfinite(gga_geoid_separation_m_) ? gga_geoid_separation_m_
                                                                       : params_.board_geoid_separation_m;
    fix->altitude = e.alt_msl_m + separation_m;
    if (e.has(EstimatePart::kHdop)) {
      covarianceFromHdop(e.hdop, params_.board_uere_m, fix->position_covariance.data());
      fix->position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_APPROXIMATED;
      ++published[static_cast<int>(EstimatePart::kHdop)];
    } else {
      fix->position_covariance.fill(0.0);
      fix->position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
    }
    board_fix_pub_.publish(fix);
    ++published[static_cast<int>(EstimatePart::kFix)];
  }

  // Inertial position, velocity and increments, ENU in the board's world frame; the
  // board sends no covariance (all zero: unknown).
  if (e.has(EstimatePart::kPosition)) {
    const geometry_msgs::PointStamped::Ptr p = boost::make_shared<geometry_msgs::PointStamped>();
    p->header.stamp = stamp;
    p->header.frame_id = params_.board_world_frame_id;
    p->point.x = e.position_enu_m[0];
    p->point.y = e.position_enu_m[1];
    p->point.z = e.position_enu_m[2];
    board_position_pub_.publish(p);
    ++published[static_cast<int>(EstimatePart::kPosition)];
  }
  if (e.has(EstimatePart::kVelocity)) {
    const geometry_msgs::TwistWithCovarianceStamped::Ptr v =
        boost::make_shared<geometry_msgs::TwistWithCovarianceStamped>();
    v->header.stamp = stamp;
    v->header.frame_id = params_.board_world_frame_id;
    v->twist.twist.linear.x = e.velocity_enu_mps[0];
    v->twist.twist.linear.y = e.velocity_enu_mps[1];
    v->twist.twist.linear.z = e.velocity_enu_mps[2];
    board_velocity_pub_.publish(v);
    ++published[static_cast<int>(EstimatePart::kVelocity)];
  }
  if (e.has(EstimatePart::kIncrement)) {
    board_increment_pub_.publish(vector3(params_.board_world_frame_id, e.increment_enu_m));
    ++published[static_cast<int>(EstimatePart::kIncrement)];
  }

  if (drops.total() > 0)
    ROS_WARN_THROTTLE(5.0, "board sent an incomplete or impossible estimate: %llu group(s) dropped",
                      static_cast<unsigned long long>(drops.total()));
  std::lock_guard<std::mutex> lock(stats_mutex_);
  for (int i = 0; i < kEstimatePartCount; ++i) {
    estimate_published_[i] += published[i];
    for (int d = 0; d < kEstimateDropCount; ++d) estimate_drops_.count[i][d] += drops.count[i][d];
  }
}

// ----------------------------------------------------------------------------------
// Commands

bool BoardDriverRos::sendCommand(const Command& command, std::string& sent_or_error) {
  char frame[32];
  const size_t len = encodeCommand(command, frame, sizeof(frame), params_.send_checksum, true);
  if (len == 0) {
    sent_or_error = "command does not encode";
    return false;
  }
  std::lock_guard<std::mutex> lock(write_mutex_);
  if (!port_.isOpen()) {
    sent_or_error = "board not connected (" + params_.port + ")";
    return false;
  }
  std::string error;
  if (!port_.write(frame, len, 500, &error)) {
    sent_or_error = port_.isOpen() || error != "serial port is not open"
                        ? "write failed: " + error
                        : "board not connected (" + params_.port + ")";
    return false;
  }
  sent_or_error.assign(frame, len - 2);  // without CR LF, for display
  return true;
}

bool BoardDriverRos::onSendFrame(SendFrame::Request& req, SendFrame::Response& res) {
  Command command;
  std::string error;
  if (req.frame.size() > 64 || !parseCommand(req.frame, command, error)) {
    res.success = false;
    res.message = req.frame.size() > 64 ? "refused: longer than any command" : "refused: " + error;
    ROS_WARN("~send_frame %s", res.message.c_str());
    return true;
  }
  res.success = sendCommand(command, res.message);
  if (res.success && command.code == 'S') streaming_wanted_ = (command.arg == 1);
  ROS_INFO("~send_frame: %s%s", res.success ? "sent " : "failed: ", res.message.c_str());
  return true;
}

bool BoardDriverRos::onSetStreaming(std_srvs::SetBool::Request& req,
                                    std_srvs::SetBool::Response& res) {
  res.success = sendCommand(Command{'S', req.data ? 1u : 0u}, res.message);
  if (res.success) streaming_wanted_ = req.data;
  return true;
}

bool BoardDriverRos::onGather(Gather::Request& req, Gather::Response& res) {
  if (req.count < 1 || req.count > kMaxGatherCount) {
    res.success = false;
    res.message = "count must be 1.." + std::to_string(kMaxGatherCount);
    return true;
  }
  std::lock_guard<std::mutex> one_at_a_time(gather_call_mutex_);
  const double timeout_s = req.timeout_s > 0 ? req.timeout_s : req.count / 100.0 + 2.0;
  const bool was_streaming = streaming_wanted_ && params_.mode == "stream";
  std::string result;
  if (was_streaming) {
    sendCommand(Command{'S', 0}, result);
    ros::WallDuration(0.05).sleep();  // let frames already on the line drain
  }
  {
    std::lock_guard<std::mutex> lock(gather_mutex_);
    gathered_.clear();
    gathered_.reserve(req.count);
    gather_target_ = req.count;
    gathering_ = true;
  }
  bool ok = sendCommand(Command{'G', req.count}, result);
  {
    std::unique_lock<std::mutex> lock(gather_mutex_);
    if (ok) {
      gather_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                          [this] { return stop_ || gathered_.size() >= gather_target_; });
    }
    gathering_ = false;
    res.samples.swap(gathered_);
  }
  if (was_streaming) sendCommand(Command{'S', 1}, result);
  res.success = ok && res.samples.size() == req.count;
  if (!ok) {
    res.message = "could not send the gather command: " + result;
  } else if (!res.success) {
    res.message = "timed out after " + std::to_string(timeout_s) + " s with " +
                  std::to_string(res.samples.size()) + " of " + std::to_string(req.count) +
                  " samples";
  } else {
    res.message = "gathered " + std::to_string(res.samples.size()) + " samples";
  }
  return true;
}

// ----------------------------------------------------------------------------------
// Diagnostics: the thesis's status flags (table 12) in ROS form.

void BoardDriverRos::diagnoseConnection(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const double now = steadyNowS();
  const double silent_s = now - last_data_steady_s_;
  if (!connected_) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "disconnected: %s",
                  last_port_error_.empty() ? "opening" : last_port_error_.c_str());
  } else if (silent_s > params_.no_data_timeout_s) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "connected, no frames for %.1f s",
                  silent_s);
  } else if (!last_board_error_.empty()) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "streaming; board error: %s",
                  last_board_error_.c_str());
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "streaming");
  }
  stat.add("port", params_.port);
  stat.add("baud", params_.baud);
  stat.add("mode", params_.mode);
  stat.add("reconnects", reconnects_);
  stat.add("board clock resets", board_resets_);
  stat.add("board clock drift (ppm)", drift_ppm_);
  stat.add("host clock steps", host_clock_steps_);
  stat.add("frames before /clock (dropped)", frames_before_clock_);
  stat.add("last host clock step (s)", last_host_clock_step_s_);
  stat.add("board errors (E frames)", board_errors_);
  stat.add("last board error", last_board_error_);
  stat.add("board log messages (L frames)", board_logs_);

  const double dt = std::max(now - last_diag_steady_s_, 1e-3);
  const uint64_t counts[5] = {imu_count_, mag_count_, pressure_count_, temperature_count_,
                              gps_count_};
  const char* names[5] = {"rate imu (Hz)", "rate mag (Hz)", "rate pressure (Hz)",
                          "rate temperature (Hz)", "rate gps sentences (Hz)"};
  for (int i = 0; i < 5; ++i) {
    stat.add(names[i], (counts[i] - last_diag_counts_[i]) / dt);
    last_diag_counts_[i] = counts[i];
  }
  last_diag_steady_s_ = now;
}

// Publishes at once when a sensor's state changed since the last publication.
void BoardDriverRos::updateDiagnostics() {
  std::string signature;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    const double now = steadyNowS();
    for (const SensorWatch& w : sensors_) signature += static_cast<char>('0' + static_cast<int>(w.health(now)));
    signature.append(board_status_.code, kBoardElements);
    signature += connected_ ? 'c' : 'd';
  }
  // The updater's own period runs on ROS time, which a stepped clock would hold back:
  // publish on the monotonic clock, every second and at every change.
  const double now = steadyNowS();
  if (signature != health_signature_ || now - last_publish_steady_s_ >= 1.0) {
    health_signature_ = signature;
    last_publish_steady_s_ = now;
    diagnostics_.force_update();
  }
}

// One sensor: its readings' arrival and, where the firmware sends it, the board's flag.
void BoardDriverRos::diagnoseSensor(diagnostic_updater::DiagnosticStatusWrapper& stat, int sensor) {
  static const BoardElement kElement[] = {BoardElement::kAccelerometer, BoardElement::kMagnetometer,
                                          BoardElement::kBarometer, BoardElement::kGps};
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const double now = steadyNowS();
  const SensorWatch& w = sensors_[sensor];
  const SensorHealth health = w.health(now);
  // The accelerometer and gyroscope share one message; the board flags them apart.
  BoardElement element = kElement[sensor];
  const char* element_name = kSensorNames[sensor];
  if (sensor == kSensorImu && !board_status_.failed(element) &&
      board_status_.failed(BoardElement::kGyroscope)) {
    element = BoardElement::kGyroscope;
    element_name = "gyroscope";
  }
  const char code = board_status_.code[static_cast<int>(element)];
  using diagnostic_msgs::DiagnosticStatus;
  if (board_status_.failed(element)) {
    stat.summaryf(DiagnosticStatus::ERROR, "board reports %s: %s", element_name, BoardStatus::describe(code));
  } else if (health == SensorHealth::kError) {
    stat.summaryf(DiagnosticStatus::ERROR, "no readings for %.1f s", w.silentS(now));
  } else if (health == SensorHealth::kWarn) {
    stat.summaryf(DiagnosticStatus::WARN, "no readings for %.1f s", w.silentS(now));
  } else if (health == SensorHealth::kNotSeen) {
    stat.summary(DiagnosticStatus::WARN, "no readings yet");
  } else {
    stat.summary(DiagnosticStatus::OK, "readings arriving");
  }
  stat.add("silent (s)", health == SensorHealth::kNotSeen ? -1.0 : w.silentS(now));
  stat.add("board status", BoardStatus::describe(code));
}

// The board's estimate: what was published and what was left out, by group and reason.
void BoardDriverRos::diagnoseEstimate(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const uint64_t dropped = estimate_drops_.total();
  uint64_t published = 0;
  for (uint64_t c : estimate_published_) published += c;
  if (dropped > estimate_drops_reported_) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%llu incomplete or impossible groups dropped",
                  static_cast<unsigned long long>(dropped - estimate_drops_reported_));
  } else if (published == 0) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "the board sends no estimate");
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing");
  }
  estimate_drops_reported_ = dropped;
  uint64_t by_reason[kEstimateDropCount] = {};
  for (int i = 0; i < kEstimatePartCount; ++i) {
    const std::string name = estimatePartName(static_cast<EstimatePart>(i));
    uint64_t part_dropped = 0;
    for (int d = 0; d < kEstimateDropCount; ++d) {
      part_dropped += estimate_drops_.count[i][d];
      by_reason[d] += estimate_drops_.count[i][d];
    }
    stat.add(name + " published", estimate_published_[i]);
    stat.add(name + " dropped", part_dropped);
  }
  stat.add("dropped: incomplete", by_reason[static_cast<int>(EstimateDrop::kIncomplete)]);
  stat.add("dropped: out of range", by_reason[static_cast<int>(EstimateDrop::kOutOfRange)]);
}

void BoardDriverRos::diagnoseCounters(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  const DecoderCounters& c = counters_snapshot_;
  if (c.samples_lost > 0 || c.frames_dropped > 0) {
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "%llu frames dropped, %llu samples lost",
                  static_cast<unsigned long long>(c.frames_dropped),
                  static_cast<unsigned long long>(c.samples_lost));
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "no loss");
  }
  stat.add("frames decoded", c.frames_decoded);
  stat.add("frames dropped", c.frames_dropped);
  stat.add("dropped: too long", c.too_long);
  stat.add("dropped: bad byte", c.bad_byte);
  stat.add("dropped: bad checksum", c.bad_checksum);
  stat.add("dropped: truncated", c.truncated);
  stat.add("dropped: malformed", c.malformed);
  stat.add("dropped: wrong destination", c.wrong_destination);
  stat.add("dropped: unknown code", c.unknown_code);
  stat.add("bytes skipped", c.bytes_skipped);
  stat.add("checksum errors", c.checksum_errors);
  stat.add("unknown fields", c.unknown_fields);
  stat.add("bad values", c.bad_values);
  stat.add("samples lost", c.samples_lost);
  stat.add("imu messages", imu_count_);
  stat.add("imu messages with clipped readings", saturated_);
  stat.add("imu messages missing accel or gyro", incomplete_imu_);
  stat.add("mag messages", mag_count_);
  stat.add("pressure messages", pressure_count_);
  stat.add("gps sentences", gps_count_);
}

}  // namespace imu_board
