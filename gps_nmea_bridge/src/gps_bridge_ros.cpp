#include "gps_nmea_bridge/gps_bridge_ros.h"

#include <cmath>

#include <GeographicLib/Geoid.hpp>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/TimeReference.h>

#include "imu_stack_msgs/GeoidSeparation.h"

#include "gps_nmea_bridge/serial_line.h"

namespace gps_nmea {
namespace {

const char* kind_name(uint32_t kind, char* buf) {
  if (kind == 0) return "unknown";
  buf[0] = static_cast<char>(kind >> 16);
  buf[1] = static_cast<char>(kind >> 8);
  const char* type = to_string(static_cast<SentenceType>((kind & 0xff) - 1));
  buf[2] = type[0];
  buf[3] = type[1];
  buf[4] = type[2];
  buf[5] = '\0';
  return buf;
}

// A yaw as sensor_msgs/Imu with only an orientation: yaw about z, roll and pitch not
// measured (kUnmeasuredVariance), angular velocity and acceleration not provided
// (covariance element 0 = -1, as sensor_msgs/Imu says).
sensor_msgs::Imu yaw_message(const std_msgs::Header& header, const Yaw& yaw) {
  sensor_msgs::Imu m;
  m.header = header;
  m.orientation.w = std::cos(0.5 * yaw.yaw_rad);
  m.orientation.z = std::sin(0.5 * yaw.yaw_rad);
  m.orientation_covariance[0] = kUnmeasuredVariance;
  m.orientation_covariance[4] = kUnmeasuredVariance;
  m.orientation_covariance[8] = yaw.variance_rad2;
  m.angular_velocity_covariance[0] = -1.0;
  m.linear_acceleration_covariance[0] = -1.0;
  return m;
}

void ensure_positive(const char* name, double* value, double def) {
  if (std::isfinite(*value) && *value > 0.0) return;
  ROS_ERROR("gps_nmea_bridge: ~%s must be positive; using %g", name, def);
  *value = def;
}

}  // namespace

GpsBridgeRos::GpsBridgeRos(ros::NodeHandle& nh, ros::NodeHandle& pnh) : updater_(nh, pnh, pnh.getNamespace()) {
  pnh.param<std::string>("frame_id", frame_id_, "gps");
  pnh.param<std::string>("port", port_, "");
  pnh.param("baud", baud_, 9600);
  pnh.param("use_gnss_time", use_gnss_time_, false);
  bool require_checksum = false;
  pnh.param("require_checksum", require_checksum, false);
  pnh.param("epoch_timeout_s", epoch_timeout_s_, 0.3);
  pnh.param("fix_timeout_s", fix_timeout_s_, 2.0);
  pnh.param("uere_m", conversion_.uere_m, conversion_.uere_m);
  pnh.param("uere_dgps_m", conversion_.uere_dgps_m, conversion_.uere_dgps_m);
  pnh.param("uere_rtk_float_m", conversion_.uere_rtk_float_m, conversion_.uere_rtk_float_m);
  pnh.param("uere_rtk_fixed_m", conversion_.uere_rtk_fixed_m, conversion_.uere_rtk_fixed_m);
  for (double* u : {&conversion_.uere_m, &conversion_.uere_dgps_m, &conversion_.uere_rtk_float_m,
                    &conversion_.uere_rtk_fixed_m}) {
    if (!std::isfinite(*u) || *u <= 0.0) {
      ROS_ERROR("gps_nmea_bridge: UERE parameters must be positive metres; using 4.0");
      *u = 4.0;
    }
  }
  if (!std::isfinite(epoch_timeout_s_) || epoch_timeout_s_ <= 0.0) epoch_timeout_s_ = 0.3;
  pnh.param("heading_stddev_rad", motion_.heading_stddev_rad, motion_.heading_stddev_rad);
  pnh.param("velocity_stddev_mps", motion_.velocity_stddev_mps, motion_.velocity_stddev_mps);
  ensure_positive("heading_stddev_rad", &motion_.heading_stddev_rad, MotionConfig{}.heading_stddev_rad);
  ensure_positive("velocity_stddev_mps", &motion_.velocity_stddev_mps, MotionConfig{}.velocity_stddev_mps);
  pnh.param("course_min_speed_mps", motion_.course_min_speed_mps, motion_.course_min_speed_mps);
  if (!std::isfinite(motion_.course_min_speed_mps) || motion_.course_min_speed_mps < 0.0) {
    ROS_ERROR("gps_nmea_bridge: ~course_min_speed_mps must be >= 0; using 1.0");
    motion_.course_min_speed_mps = 1.0;
  }
  ParserOptions options;
  options.require_checksum = require_checksum;
  stream_.parser().set_options(options);

  std::string geoid_model, geoid_path;
  pnh.param<std::string>("geoid_model", geoid_model, "egm96-5");
  pnh.param<std::string>("geoid_path", geoid_path, "");
  try {
    geoid_ = std::make_unique<GeographicLib::Geoid>(geoid_model, geoid_path);
    ROS_INFO("gps_nmea_bridge: geoid model %s loaded for receivers without geoid separation",
             geoid_model.c_str());
    geoid_tracker_ = GeoidSeparationTracker([this](double lat, double lon) -> std::optional<double> {
      try {
        return (*geoid_)(lat, lon);
      } catch (const std::exception&) {
        return std::nullopt;
      }
    });
  } catch (const std::exception& e) {
    ROS_INFO("gps_nmea_bridge: no geoid model (%s); receivers that send no geoid "
             "separation will get MSL altitude (warned once)", e.what());
  }

  fix_pub_ = nh.advertise<sensor_msgs::NavSatFix>("gps/fix", 10);
  vel_pub_ = nh.advertise<geometry_msgs::TwistStamped>("gps/vel", 10);
  vel_cov_pub_ = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("gps/vel_cov", 10);
  heading_pub_ = nh.advertise<sensor_msgs::Imu>("gps/heading", 10);
  course_pub_ = nh.advertise<sensor_msgs::Imu>("gps/course", 10);
  time_pub_ = nh.advertise<sensor_msgs::TimeReference>("gps/time_reference", 10);
  // Latched: a consumer started late still learns the separation before the next fix.
  geoid_pub_ = nh.advertise<imu_stack_msgs::GeoidSeparation>("gps/geoid_separation", 1, /*latch=*/true);

  updater_.setHardwareID(port_.empty() ? "nmea-topic" : port_);
  updater_.add("GPS", this, &GpsBridgeRos::diagnose);
  diag_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    updater_.update();
    warn_about_damage();
  });
  quiet_timer_ = nh.createTimer(ros::Duration(0.05), &GpsBridgeRos::on_quiet_timer, this);

  if (port_.empty()) {
    sentence_sub_ = nh.subscribe("gps/nmea_sentence", 100, &GpsBridgeRos::on_sentence, this);
    port_state_ = "topic gps/nmea_sentence";
  } else {
    port_state_ = "opening";
    serial_thread_ = std::thread(&GpsBridgeRos::serial_loop, this);
  }
}

GpsBridgeRos::~GpsBridgeRos() {
  stop_ = true;
  if (serial_thread_.joinable()) serial_thread_.join();
}

void GpsBridgeRos::on_sentence(const imu_stack_msgs::NmeaSentence::ConstPtr& msg) {
  const ros::Time stamp = msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp;
  std::lock_guard<std::mutex> lock(mutex_);
  last_sentence_time_ = ros::Time::now();
  stream_.feed_sentence(msg->sentence, stamp.toSec(), [this](const Fix& f) { on_fix(f); });
}

void GpsBridgeRos::serial_loop() {
  SerialLine line;
  double backoff_s = 0.1;
  char buffer[512];
  while (!stop_ && ros::ok()) {
    if (!line.is_open()) {
      std::string error;
      if (line.open(port_, baud_, &error)) {
        ROS_INFO("gps_nmea_bridge: opened %s at %d baud", port_.c_str(), baud_);
        std::lock_guard<std::mutex> lock(mutex_);
        stream_.splitter().reset();  // bytes of a cut-off sentence must not join the next
        port_state_ = "open";
        backoff_s = 0.1;
      } else {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          port_state_ = "cannot open: " + error;
        }
        ROS_WARN_THROTTLE(10.0, "gps_nmea_bridge: %s; retrying", error.c_str());
        ros::WallDuration(backoff_s).sleep();
        backoff_s = std::min(1.0, backoff_s * 2.0);  // back-off, at most 1 s
        continue;
      }
    }
    std::string error;
    const long n = line.read(buffer, sizeof buffer, 100, &error);
    if (n < 0) {
      ROS_WARN("gps_nmea_bridge: lost %s (%s); reopening", port_.c_str(), error.c_str());
      line.close();
      std::lock_guard<std::mutex> lock(mutex_);
      ++port_reopens_;
      port_state_ = "lost: " + error;
      continue;
    }
    if (n == 0) continue;
    const ros::Time now = ros::Time::now();
    std::lock_guard<std::mutex> lock(mutex_);
    last_sentence_time_ = now;
    stream_.feed(buffer, static_cast<std::size_t>(n), now.toSec(), [this](const Fix& f) { on_fix(f); });
  }
}

void GpsBridgeRos::on_quiet_timer(const ros::TimerEvent&) {
  // A receiver whose last sentence of a cycle is not known yet: close the epoch once
  // the line has been quiet for epoch_timeout_s.
  std::lock_guard<std::mutex> lock(mutex_);
  if (stream_.assembler().open() && !last_sentence_time_.isZero() &&
      (ros::Time::now() - last_sentence_time_).toSec() > epoch_timeout_s_) {
    stream_.assembler().flush([this](const Fix& f) { on_fix(f); });
  }
}

void GpsBridgeRos::on_fix(const Fix& fix) {
  const GeoidSeparation geoid = geoid_tracker_.update(fix);
  const NavSatResult nav = to_navsat(fix, conversion_, geoid.separation_m);
  if (nav.altitude_is_msl && !warned_msl_) {
    warned_msl_ = true;
    ROS_WARN("gps_nmea_bridge: the receiver sends no geoid separation and no geoid model "
             "is installed: gps/fix altitude is above MSL, not the WGS 84 ellipsoid "
             "(gps/geoid_separation says SOURCE_NONE)");
  }
  if (geoid.source != last_geoid_source_ && fix.has_position()) {
    ROS_INFO("gps_nmea_bridge: geoid separation from %s: %.2f m (gps/geoid_separation)",
             to_string(geoid.source), geoid.separation_m.value_or(0.0));
    last_geoid_source_ = geoid.source;
  }
  ros::Time stamp;
  stamp.fromSec(fix.stamp);
  const std::optional<double> gnss_time = unix_time_s(fix);
  ros::Time gnss_stamp;
  if (gnss_time && *gnss_time > 0.0) gnss_stamp.fromSec(*gnss_time);
  const ros::Time header_stamp = use_gnss_time_ && !gnss_stamp.isZero() ? gnss_stamp : stamp;

  sensor_msgs::NavSatFix out;
  out.header.stamp = header_stamp;
  out.header.frame_id = frame_id_;
  out.status.status = nav.status;
  out.status.service = nav.service;
  out.latitude = nav.latitude_deg;
  out.longitude = nav.longitude_deg;
  out.altitude = nav.altitude_m;
  for (int i = 0; i < 9; ++i) out.position_covariance[i] = nav.covariance[i];
  out.position_covariance_type = nav.covariance_type;
  fix_pub_.publish(out);
  ++fixes_published_;
  if (fix.has_position()) {
    imu_stack_msgs::GeoidSeparation g;
    g.header = out.header;
    g.geoid_separation_m = geoid.separation_m.value_or(0.0);  // none: gps/fix altitude is MSL
    g.source = static_cast<uint8_t>(geoid.source);
    geoid_pub_.publish(g);
    last_geoid_ = geoid;
  }
  if (nav.status != kNoFix) last_position_time_ = ros::Time::now();

  if (const auto v = enu_velocity(fix)) {
    geometry_msgs::TwistStamped vel;
    vel.header = out.header;
    vel.twist.linear.x = v->east_mps;
    vel.twist.linear.y = v->north_mps;
    vel_pub_.publish(vel);
    // The same with its covariance: NMEA reports no velocity accuracy, so the parameter's.
    geometry_msgs::TwistWithCovarianceStamped vel_cov;
    vel_cov.header = out.header;
    vel_cov.twist.twist = vel.twist;
    const std::array<double, 9> c = velocity_covariance_enu(motion_);
    for (int i = 0; i < 9; ++i) vel_cov.twist.covariance[6 * (i / 3) + i % 3] = c[i];
    for (int i = 3; i < 6; ++i) vel_cov.twist.covariance[7 * i] = kUnmeasuredVariance;  // no angular rate
    vel_cov_pub_.publish(vel_cov);
  }
  if (const auto yaw = heading_yaw(fix, motion_)) {
    heading_pub_.publish(yaw_message(out.header, *yaw));
    ++headings_published_;
  }
  if (const auto yaw = course_yaw(fix, motion_)) {
    course_pub_.publish(yaw_message(out.header, *yaw));
    ++courses_published_;
  } else if (enu_velocity(fix)) {
    ++courses_below_speed_;
  }
  if (!gnss_stamp.isZero()) {
    sensor_msgs::TimeReference tr;
    tr.header.stamp = stamp;
    tr.header.frame_id = frame_id_;
    tr.time_ref = gnss_stamp;
    tr.source = "gps";
    time_pub_.publish(tr);
  }
  last_fix_ = fix;
}

void GpsBridgeRos::warn_about_damage() {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& p = stream_.parser().counters();
  const auto& s = stream_.splitter().counters();
  const uint64_t damaged = p.bad_checksum + p.malformed + s.truncated + s.overlong;
  if (damaged == damaged_reported_) return;
  ROS_WARN_THROTTLE(10.0,
                    "gps_nmea_bridge: damaged NMEA input (so far %llu bad checksums, %llu "
                    "malformed, %llu cut off, %llu over-long sentences, %llu noise bytes): wrong "
                    "baud rate or a noisy line? Dropped; see diagnostics",
                    static_cast<unsigned long long>(p.bad_checksum),
                    static_cast<unsigned long long>(p.malformed),
                    static_cast<unsigned long long>(s.truncated),
                    static_cast<unsigned long long>(s.overlong),
                    static_cast<unsigned long long>(s.noise_bytes));
  damaged_reported_ = damaged;
}

void GpsBridgeRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::Time now = ros::Time::now();
  const auto& p = stream_.parser().counters();
  const auto& s = stream_.splitter().counters();
  const auto& a = stream_.assembler().counters();
  const double since_sentence = last_sentence_time_.isZero() ? -1.0 : (now - last_sentence_time_).toSec();
  const double fix_age = last_position_time_.isZero() ? -1.0 : (now - last_position_time_).toSec();
  if (since_sentence < 0.0 || since_sentence > fix_timeout_s_) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no NMEA sentences");
  } else if (fix_age < 0.0 || fix_age > fix_timeout_s_) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no fix");
  } else if (last_geoid_.source == GeoidSource::kNone) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "fix; no geoid separation (receiver sends none, no geoid model): gps/fix altitude is MSL");
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "fix");
  }
  stat.add("input", port_state_);
  stat.add("port reopens", port_reopens_);
  stat.add("fix age [s]", fix_age);
  stat.add("fixes published", fixes_published_);
  stat.add("headings published", headings_published_);
  stat.add("headings invalid (THS mode)", a.heading_invalid);
  stat.add("courses published", courses_published_);
  stat.add("courses below speed", courses_below_speed_);
  stat.add("geoid separation source", to_string(last_geoid_.source));
  stat.add("geoid separation [m]", last_geoid_.separation_m ? std::to_string(*last_geoid_.separation_m) : "unknown");
  if (last_fix_) {
    const Fix& f = *last_fix_;
    stat.add("quality", f.quality ? std::to_string(*f.quality) : "n/a");
    stat.add("mode", f.mode ? std::to_string(*f.mode) : "n/a");
    stat.add("satellites used", f.sats_used ? std::to_string(*f.sats_used) : "n/a");
    stat.add("satellites in view", f.sats_in_view ? std::to_string(*f.sats_in_view) : "n/a");
    stat.add("HDOP", f.hdop ? std::to_string(*f.hdop) : "n/a");
    stat.add("VDOP", f.vdop ? std::to_string(*f.vdop) : "n/a");
    stat.add("PDOP", f.pdop ? std::to_string(*f.pdop) : "n/a");
  }
  stat.add("sentences", p.frames);
  stat.add("decoded", p.decoded);
  stat.add("bad checksum", p.bad_checksum);
  stat.add("no checksum", p.no_checksum);
  stat.add("proprietary", p.proprietary);
  stat.add("unknown", p.unknown);
  stat.add("malformed", p.malformed);
  stat.add("repaired", p.repaired);
  stat.add("truncated", s.truncated);
  stat.add("over-long", s.overlong);
  stat.add("noise bytes", s.noise_bytes);
  stat.add("late sentences", a.late);
  stat.add("epochs", a.epochs);
  char buf[8];
  stat.add("cycle ends with", kind_name(stream_.assembler().learned_end_kind(), buf));
}

}  // namespace gps_nmea
