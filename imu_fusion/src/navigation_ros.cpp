#include "imu_fusion/navigation_ros.h"

#include <boost/make_shared.hpp>
#include <geometry_msgs/TransformStamped.h>

#include <boost/any.hpp>
#include <dynamic_reconfigure/config_tools.h>

#include <cmath>
#include <vector>

namespace imu_fusion {

namespace nav = navigation;

namespace {

nav::Vec3 paramVec3(const ros::NodeHandle& pnh, const std::string& name, const nav::Vec3& def) {
  std::vector<double> v;
  if (!pnh.getParam(name, v)) return def;
  if (v.size() != 3) {
    ROS_WARN("navigation: ~%s must have 3 elements, using the default", name.c_str());
    return def;
  }
  return nav::Vec3(v[0], v[1], v[2]);
}

void fillPose(const nav::Vec3& p, const nav::Quat& q, geometry_msgs::Pose& pose) {
  pose.position.x = p.x();
  pose.position.y = p.y();
  pose.position.z = p.z();
  pose.orientation.w = q.w();
  pose.orientation.x = q.x();
  pose.orientation.y = q.y();
  pose.orientation.z = q.z();
}

geometry_msgs::TransformStamped toTransform(const nav::Vec3& t, const nav::Quat& q, const ros::Time& stamp,
                                            const std::string& parent, const std::string& child) {
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp;
  tf.header.frame_id = parent;
  tf.child_frame_id = child;
  tf.transform.translation.x = t.x();
  tf.transform.translation.y = t.y();
  tf.transform.translation.z = t.z();
  tf.transform.rotation.w = q.w();
  tf.transform.rotation.x = q.x();
  tf.transform.rotation.y = q.y();
  tf.transform.rotation.z = q.z();
  return tf;
}

/// A rough 1-sigma growth for the unaided baseline (30 mg of accelerometer error):
/// it has no covariance of its own, and zeros would read as "certain".
void naiveCovariance(double t_s, boost::array<double, 36>& pose, boost::array<double, 36>& twist) {
  const double a = 0.3;
  const double sp = 1.0 + 0.5 * a * t_s * t_s, sv = 0.1 + a * t_s;
  pose.fill(0.0);
  twist.fill(0.0);
  for (int i = 0; i < 3; ++i) {
    pose[7 * i] = sp * sp;
    pose[7 * (i + 3)] = 0.01;
    twist[7 * i] = sv * sv;
    twist[7 * (i + 3)] = 1e-4;
  }
}

}  // namespace

NavigationRos::NavigationRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_, nh, /*spin_thread=*/false),
      diagnostics_(nh, pnh, pnh.getNamespace()) {
  loadParameters();
  loadAttitudeOfferParameters();
  nav_.reset(new nav::Navigator(cfg_));

  imu_sub_ = nh_.subscribe(imu_topic_, 400, &NavigationRos::onImu, this, ros::TransportHints().tcpNoDelay());
  mag_sub_ = nh_.subscribe("imu/mag", 100, &NavigationRos::onMag, this, ros::TransportHints().tcpNoDelay());
  fix_sub_ = nh_.subscribe("gps/fix", 10, &NavigationRos::onFix, this);
  vel_sub_ = nh_.subscribe("gps/vel", 10, &NavigationRos::onVelocity, this);
  alt_sub_ = nh_.subscribe(baro_topic_, 50, &NavigationRos::onAltitude, this);
  geoid_sub_ = nh_.subscribe("gps/geoid_separation", 10, &NavigationRos::onGeoidSeparation, this);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry/filtered", 50);
  naive_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry/naive", 50);
  fix_pub_ = nh_.advertise<sensor_msgs::NavSatFix>("gps/filtered", 10);
  accel_pub_ = nh_.advertise<geometry_msgs::AccelWithCovarianceStamped>("accel/filtered", 50);
  if (offer_attitude_) attitude_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data_nav", 50);
  // /tf as tf2_ros::TransformBroadcaster advertises it (absolute name, queue 100), but
  // published as a shared pointer (the broadcaster publishes by value).
  tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
  reset_srv_ = pnh_.advertiseService("reset", &NavigationRos::onReset, this);
  advertiseControl();
  diagnostics_.setHardwareID("navigation");
  diagnostics_.add("navigation filter", this, &NavigationRos::diagnose);
  ROS_INFO("navigation: mode %s, IMU from %s, frames %s/%s/%s%s", naive_mode_ ? "naive" : "eskf",
           nh_.resolveName(imu_topic_).c_str(), map_frame_.c_str(), odom_frame_.c_str(), base_frame_.c_str(),
           publish_map_odom_ ? "" : " (no map->odom)");
}

void NavigationRos::loadParameters() {
  pnh_.param<std::string>("map_frame", map_frame_, "map");
  pnh_.param<std::string>("odom_frame", odom_frame_, "odom");
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param<std::string>("imu_topic", imu_topic_, "imu/data_raw");
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("publish_map_odom", publish_map_odom_, true);
  pnh_.param("publish_rate_hz", publish_rate_hz_, 50.0);
  pnh_.param("imu_tf_timeout_s", imu_tf_timeout_s_, 2.0);
  std::string mode;
  pnh_.param<std::string>("mode", mode, "eskf");
  if (mode != "eskf" && mode != "naive") {
    ROS_WARN("navigation: ~mode '%s' unknown (eskf|naive), using eskf", mode.c_str());
    mode = "eskf";
  }
  naive_mode_ = mode == "naive";

  nav::NavigatorConfig& c = cfg_;
  nav::ProcessNoise& n = c.process_noise;
  pnh_.param("accel_noise_density_mps2_rthz", n.accel_noise_density_mps2_rthz, n.accel_noise_density_mps2_rthz);
  pnh_.param("gyro_noise_density_rps_rthz", n.gyro_noise_density_rps_rthz, n.gyro_noise_density_rps_rthz);
  pnh_.param("accel_bias_random_walk_mps3_rthz", n.accel_bias_random_walk_mps3_rthz, n.accel_bias_random_walk_mps3_rthz);
  pnh_.param("gyro_bias_random_walk_rps2_rthz", n.gyro_bias_random_walk_rps2_rthz, n.gyro_bias_random_walk_rps2_rthz);
  pnh_.param("baro_bias_random_walk_m_rthz", n.baro_bias_random_walk_m_rthz, n.baro_bias_random_walk_m_rthz);
  pnh_.param("gps_bias_stddev_h_m", n.gps_bias_stddev_h_m, n.gps_bias_stddev_h_m);
  pnh_.param("gps_bias_stddev_v_m", n.gps_bias_stddev_v_m, n.gps_bias_stddev_v_m);
  pnh_.param("gps_bias_time_constant_s", n.gps_bias_time_constant_s, n.gps_bias_time_constant_s);

  pnh_.param("gravity_mps2", c.gravity_mps2, c.gravity_mps2);
  pnh_.param("gravity_from_latitude", c.gravity_from_latitude, c.gravity_from_latitude);
  c.accel_lever_arm_m = paramVec3(pnh_, "accel_lever_arm_m", c.accel_lever_arm_m);
  pnh_.param("angular_accel_time_constant_s", c.angular_accel_time_constant_s, c.angular_accel_time_constant_s);
  c.gps_antenna_lever_arm_m = paramVec3(pnh_, "gps_antenna_lever_arm_m", c.gps_antenna_lever_arm_m);

  std::vector<double> datum;
  if (pnh_.getParam("datum", datum) && !datum.empty()) {
    if (datum.size() == 3 && std::isfinite(datum[0]) && std::isfinite(datum[1]) && std::isfinite(datum[2])) {
      c.datum_fixed = true;
      c.datum_latitude_deg = datum[0];
      c.datum_longitude_deg = datum[1];
      c.datum_altitude_m = datum[2];
    } else {
      ROS_WARN("navigation: ~datum must be [lat_deg, lon_deg, alt_m]; using the first good fix");
    }
  }

  pnh_.param("init_window_s", c.init_window_s, c.init_window_s);
  pnh_.param("init_rest_max_gyro_std_rps", c.init_rest_max_gyro_std_rps, c.init_rest_max_gyro_std_rps);
  pnh_.param("init_rest_max_accel_std_mps2", c.init_rest_max_accel_std_mps2, c.init_rest_max_accel_std_mps2);
  pnh_.param("init_tilt_stddev_rad", c.init_tilt_stddev_rad, c.init_tilt_stddev_rad);
  pnh_.param("init_yaw_stddev_rad", c.init_yaw_stddev_rad, c.init_yaw_stddev_rad);
  pnh_.param("init_velocity_stddev_mps", c.init_velocity_stddev_mps, c.init_velocity_stddev_mps);
  pnh_.param("init_gyro_bias_stddev_rps", c.init_gyro_bias_stddev_rps, c.init_gyro_bias_stddev_rps);
  pnh_.param("init_accel_bias_stddev_mps2", c.init_accel_bias_stddev_mps2, c.init_accel_bias_stddev_mps2);

  pnh_.param("gate_probability", c.gate_probability, c.gate_probability);
  pnh_.param("gps_reacquire_after_rejections", c.gps_reacquire_after_rejections, c.gps_reacquire_after_rejections);
  pnh_.param("accel_clip_mps2", c.accel_clip_mps2, c.accel_clip_mps2);
  pnh_.param("gps_delay_s", c.gps_delay_s, c.gps_delay_s);
  if (!std::isfinite(c.gps_delay_s) || c.gps_delay_s < 0.0 || c.gps_delay_s > 1.0) {
    ROS_WARN("navigation: ~gps_delay_s %.3f outside [0, 1] s, using 0.05", c.gps_delay_s);
    c.gps_delay_s = 0.05;
  }
  pnh_.param("gps_velocity_vertical", c.gps_velocity_vertical, c.gps_velocity_vertical);
  pnh_.param("gps_default_stddev_m", c.gps_default_stddev_m, c.gps_default_stddev_m);
  pnh_.param("gps_horizontal_stddev_floor_m", c.gps_horizontal_stddev_floor_m, c.gps_horizontal_stddev_floor_m);
  pnh_.param("gps_vertical_stddev_floor_m", c.gps_vertical_stddev_floor_m, c.gps_vertical_stddev_floor_m);
  pnh_.param("use_gps_velocity", c.use_gps_velocity, c.use_gps_velocity);
  pnh_.param("gps_velocity_stddev_mps", c.gps_velocity_stddev_mps, c.gps_velocity_stddev_mps);
  pnh_.param("gps_velocity_stddev_floor_mps", c.gps_velocity_stddev_floor_mps, c.gps_velocity_stddev_floor_mps);
  pnh_.param("use_gps_heading", c.use_gps_heading, c.use_gps_heading);
  pnh_.param("gps_heading_min_speed_mps", c.gps_heading_min_speed_mps, c.gps_heading_min_speed_mps);
  pnh_.param("crab_angle_tolerance_rad", c.crab_angle_tolerance_rad, c.crab_angle_tolerance_rad);
  pnh_.param("use_baro", c.use_baro, c.use_baro);
  pnh_.param("baro_default_stddev_m", c.baro_default_stddev_m, c.baro_default_stddev_m);
  pnh_.param("baro_stddev_floor_m", c.baro_stddev_floor_m, c.baro_stddev_floor_m);
  pnh_.param<std::string>("baro_topic", baro_topic_, baro_topic_);
  pnh_.param("baro_reacquire_after_rejections", c.baro_reacquire_after_rejections, c.baro_reacquire_after_rejections);
  pnh_.param("baro_level_time_s", c.baro_level_time_s, c.baro_level_time_s);
  if (!std::isfinite(c.baro_level_time_s)) {
    ROS_WARN("navigation: ~baro_level_time_s must be a number of seconds, using 5");
    c.baro_level_time_s = 5.0;
  }
  pnh_.param("takeoff_altitude_m", takeoff_altitude_msl_m_, takeoff_altitude_msl_m_);
  pnh_.param("takeoff_altitude_stddev_m", c.takeoff_altitude_stddev_m, c.takeoff_altitude_stddev_m);
  if (!std::isfinite(c.takeoff_altitude_stddev_m) || c.takeoff_altitude_stddev_m <= 0.0) {
    ROS_WARN("navigation: ~takeoff_altitude_stddev_m must be > 0 m, using 0.5");
    c.takeoff_altitude_stddev_m = 0.5;
  }
  if (std::isfinite(takeoff_altitude_msl_m_) && std::fabs(takeoff_altitude_msl_m_) > 1.0e4) {
    ROS_WARN("navigation: ~takeoff_altitude_m %.1f m is not an altitude; ignored", takeoff_altitude_msl_m_);
    takeoff_altitude_msl_m_ = std::numeric_limits<double>::quiet_NaN();
  }
  pnh_.param("geoid_separation_m", geoid_separation_m_, geoid_separation_m_);
  if (std::isfinite(geoid_separation_m_)) geoid_source_ = "parameter ~geoid_separation_m";
  c.takeoff_altitude_m = std::numeric_limits<double>::quiet_NaN();  // set once the separation is known
  pnh_.param("use_mag", c.use_mag, c.use_mag);
  pnh_.param("declination_rad", c.declination_rad, c.declination_rad);
  pnh_.param("mag_default_stddev_t", c.mag_default_stddev_t, c.mag_default_stddev_t);
  pnh_.param("mag_heading_stddev_floor_rad", c.mag_heading_stddev_floor_rad, c.mag_heading_stddev_floor_rad);
  pnh_.param("mag_field_tolerance", c.mag_field_tolerance, c.mag_field_tolerance);
  pnh_.param("mag_update_period_s", c.mag_update_period_s, c.mag_update_period_s);
  pnh_.param("use_orientation", c.use_orientation, c.use_orientation);
  pnh_.param("orientation_default_stddev_rad", c.orientation_default_stddev_rad, c.orientation_default_stddev_rad);
  pnh_.param("orientation_stddev_floor_rad", c.orientation_stddev_floor_rad, c.orientation_stddev_floor_rad);
  pnh_.param("orientation_update_period_s", c.orientation_update_period_s, c.orientation_update_period_s);
  pnh_.param("orientation_yaw_offset_rad", c.orientation_yaw_offset_rad, c.orientation_yaw_offset_rad);
  pnh_.param("max_imu_dt_s", c.max_imu_dt_s, c.max_imu_dt_s);
  pnh_.param("covariance_rate_hz", c.covariance_rate_hz, c.covariance_rate_hz);
  if (pnh_.getParam("time_jump_back_tolerance_s", c.time_jump_back_s))
    ROS_WARN("navigation: ~time_jump_back_tolerance_s is now ~time_jump_back_s (the stack's one time-jump "
             "policy): using %.3f s", c.time_jump_back_s);
  pnh_.param("time_jump_back_s", c.time_jump_back_s, c.time_jump_back_s);
  pnh_.param("max_measurement_age_s", c.max_measurement_age_s, c.max_measurement_age_s);
}

void NavigationRos::onGeoidSeparation(const imu_stack_msgs::GeoidSeparation::ConstPtr& msg) {
  if (geoid_source_ == "parameter ~geoid_separation_m") return;  // the parameter wins
  if (!std::isfinite(msg->geoid_separation_m) || std::fabs(msg->geoid_separation_m) > 200.0) {
    ROS_WARN_THROTTLE(10.0, "navigation: gps/geoid_separation %.1f m is not a geoid height; ignored",
                      msg->geoid_separation_m);
    return;
  }
  if (msg->source == imu_stack_msgs::GeoidSeparation::SOURCE_NONE) {
    geoid_source_ = "none (the GPS knows none)";
    return;
  }
  geoid_separation_m_ = msg->geoid_separation_m;
  geoid_source_ = msg->source == imu_stack_msgs::GeoidSeparation::SOURCE_RECEIVER ? "receiver" : "geoid model";
}

void NavigationRos::applyTakeoffAltitude() {
  if (takeoff_applied_ || !std::isfinite(takeoff_altitude_msl_m_) || std::isfinite(cfg_.takeoff_altitude_m) ||
      nav_->running())
    return;
  if (!std::isfinite(geoid_separation_m_)) {
    ROS_WARN_THROTTLE(10.0, "navigation: ~takeoff_altitude_m is set but no geoid separation is known "
                      "(gps/geoid_separation, ~geoid_separation_m): the level comes from the GPS");
    return;
  }
  cfg_.takeoff_altitude_m = takeoff_altitude_msl_m_ + geoid_separation_m_;
  nav_->setConfig(cfg_);
  ROS_INFO("navigation: take-off altitude %.2f m MSL + geoid separation %.2f m (%s) = %.2f m ellipsoidal",
           takeoff_altitude_msl_m_, geoid_separation_m_, geoid_source_.c_str(), cfg_.takeoff_altitude_m);
}

bool NavigationRos::resolveImuMounting(const std::string& imu_frame, const ros::Time& stamp) {
  if (mounting_known_) return true;
  if (!seen_imu_) {
    seen_imu_ = true;
    first_imu_wall_ = ros::WallTime::now();
  }
  imu_frame_id_ = imu_frame;
  if (imu_frame.empty() || imu_frame == base_frame_) {
    cfg_.body_from_imu = nav::Quat::Identity();
    mounting_known_ = true;
  } else {
    try {
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(base_frame_, imu_frame, ros::Time(0));
      cfg_.body_from_imu = nav::Quat(t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                     t.transform.rotation.z).normalized();
      mounting_known_ = true;
      ROS_INFO("navigation: %s -> %s rotation from tf (translation ignored: IMU taken at the body origin)",
               base_frame_.c_str(), imu_frame.c_str());
    } catch (const tf2::TransformException&) {
      if ((ros::WallTime::now() - first_imu_wall_).toSec() < imu_tf_timeout_s_) return false;
      ROS_WARN("navigation: no tf %s -> %s after %.1f s; assuming the IMU is aligned with %s", base_frame_.c_str(),
               imu_frame.c_str(), imu_tf_timeout_s_, base_frame_.c_str());
      cfg_.body_from_imu = nav::Quat::Identity();
      mounting_known_ = true;
    }
  }
  (void)stamp;
  nav_->setConfig(cfg_);
  return true;
}

void NavigationRos::warnRejected(nav::Sensor sensor, nav::InputResult r) {
  if (nav::isUsed(r) || r == nav::InputResult::kDecimated || r == nav::InputResult::kWaitingForInit ||
      r == nav::InputResult::kRejectedDisabled || r == nav::InputResult::kRejectedLowSpeed) {
    return;
  }
  if (r == nav::InputResult::kResetTimeJumpBack) {
    ROS_WARN("navigation: %s stamp jumped backwards: filter reset, re-initialising", nav::toString(sensor));
    return;
  }
  ROS_WARN_THROTTLE(5.0, "navigation: %s input %s", nav::toString(sensor), nav::toString(r));
}

void NavigationRos::onImu(const sensor_msgs::Imu::ConstPtr& msg) {
  // A /clock restart (bag loop) shows as ROS time going backwards.
  const ros::Time now = ros::Time::now();
  if (!last_ros_now_.isZero() && now + ros::Duration(1.0) < last_ros_now_) {
    ROS_WARN("navigation: ROS time jumped back by %.1f s: resetting", (last_ros_now_ - now).toSec());
    nav_->reset();
    takeoff_applied_ = false;  // a bag loop starts at the take-off again
    last_publish_stamp_ = ros::Time();
    tf_buffer_.clear();
    naive_start_t_s_ = -1.0;
  }
  last_ros_now_ = now;
  if (!resolveImuMounting(msg->header.frame_id, msg->header.stamp)) return;

  nav::ImuSample s;
  s.t_s = msg->header.stamp.toSec();
  s.accel_mps2 = nav::Vec3(msg->linear_acceleration.x, msg->linear_acceleration.y, msg->linear_acceleration.z);
  s.gyro_rps = nav::Vec3(msg->angular_velocity.x, msg->angular_velocity.y, msg->angular_velocity.z);
  // REP 145: orientation_covariance[0] == -1 means "no orientation" (imu/data_raw).
  if (msg->orientation_covariance[0] >= 0.0) {
    s.has_orientation = true;
    s.orientation_world_imu = nav::Quat(msg->orientation.w, msg->orientation.x, msg->orientation.y, msg->orientation.z);
    s.orientation_variance_rad2 = msg->orientation_covariance[0];
  }
  const nav::InputResult r = nav_->addImu(s);
  warnRejected(nav::Sensor::kImu, r);
  if (r == nav::InputResult::kResetTimeJumpBack) {
    tf_buffer_.clear();
    naive_start_t_s_ = -1.0;
    last_publish_stamp_ = ros::Time();
  }
  if (!nav_->running()) return;
  if (naive_start_t_s_ < 0.0) {  // first sample since (re-)initialisation
    naive_start_t_s_ = s.t_s;
    ROS_INFO("navigation: initialised at %.7f, %.7f, %.1f m (datum)", nav_->datum().latitudeDeg(),
             nav_->datum().longitudeDeg(), nav_->datum().altitudeM());
    if (nav_->takeoffLevelUsed()) {
      ROS_INFO("navigation: level from the take-off altitude (%.2f m ellipsoidal)", cfg_.takeoff_altitude_m);
      // Once: a later re-initialisation (reset service) is not at the take-off point.
      takeoff_applied_ = true;
      cfg_.takeoff_altitude_m = std::numeric_limits<double>::quiet_NaN();
      nav_->setConfig(cfg_);
    }
  }
  if (!nav::isUsed(r)) return;
  if (publish_rate_hz_ > 0.0 && !last_publish_stamp_.isZero() && msg->header.stamp > last_publish_stamp_ &&
      (msg->header.stamp - last_publish_stamp_).toSec() < 1.0 / publish_rate_hz_ - 1e-6) {
    return;
  }
  last_publish_stamp_ = msg->header.stamp;
  publish(msg->header.stamp);
  offerAttitude(*msg);
}

// The filter takes the field in the IMU's frame: a magnetometer mounted in another frame
// (its frame_id) is rotated by tf first, the rotation looked up once per frame; without
// the transform the reading is dropped and counted, never fused unrotated.
bool NavigationRos::magToImuFrame(const std::string& mag_frame, nav::Vec3& field) {
  if (mag_frame.empty() || !mounting_known_ || mag_frame == imu_frame_id_ || imu_frame_id_.empty()) return true;
  if (mag_frame != mag_frame_cached_) {
    try {
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(imu_frame_id_, mag_frame, ros::Time(0));
      imu_from_mag_ = nav::Quat(t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                t.transform.rotation.z).normalized();
      mag_frame_cached_ = mag_frame;
      ROS_INFO("navigation: imu/mag in %s: rotated into %s by tf", mag_frame.c_str(), imu_frame_id_.c_str());
    } catch (const tf2::TransformException& e) {
      ++mag_no_transform_;
      ROS_WARN_THROTTLE(5.0, "navigation: no tf %s -> %s: magnetometer reading dropped (%llu so far): %s",
                        imu_frame_id_.c_str(), mag_frame.c_str(), static_cast<unsigned long long>(mag_no_transform_),
                        e.what());
      return false;
    }
  }
  field = imu_from_mag_ * field;
  return true;
}

void NavigationRos::onMag(const sensor_msgs::MagneticField::ConstPtr& msg) {
  nav::MagSample m;
  m.t_s = msg->header.stamp.toSec();
  last_mag_t_s_ = m.t_s;
  m.field_t = nav::Vec3(msg->magnetic_field.x, msg->magnetic_field.y, msg->magnetic_field.z);
  if (!magToImuFrame(msg->header.frame_id, m.field_t)) return;
  m.variance_t2 = msg->magnetic_field_covariance[0] > 0.0 ? msg->magnetic_field_covariance[0] : -1.0;
  warnRejected(nav::Sensor::kMag, nav_->addMag(m));
}

void NavigationRos::onFix(const sensor_msgs::NavSatFix::ConstPtr& msg) {
  applyTakeoffAltitude();  // before the fix that may initialise the filter
  nav::GpsFix f;
  f.t_s = msg->header.stamp.toSec();
  f.latitude_deg = msg->latitude;
  f.longitude_deg = msg->longitude;
  f.altitude_m = msg->altitude;
  f.has_fix = msg->status.status >= sensor_msgs::NavSatStatus::STATUS_FIX;
  f.covariance_known = msg->position_covariance_type != sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) f.covariance_enu_m2(r, c) = msg->position_covariance[3 * r + c];
  warnRejected(nav::Sensor::kGpsFix, nav_->addGpsFix(f));
}

void NavigationRos::onVelocity(const geometry_msgs::TwistStamped::ConstPtr& msg) {
  nav::GpsVelocity v;
  v.t_s = msg->header.stamp.toSec();
  v.velocity_enu_mps = nav::Vec3(msg->twist.linear.x, msg->twist.linear.y, msg->twist.linear.z);
  warnRejected(nav::Sensor::kGpsVelocity, nav_->addGpsVelocity(v));
}

void NavigationRos::onAltitude(const imu_stack_msgs::Altitude::ConstPtr& msg) {
  // The filter's barometer offset is a state of its own (seeded from its height): only
  // the barometer's changes count. altitude_relative_m never steps when baro_altitude
  // sets its level (a GPS reference: tens of seconds of good fixes), and the message's
  // variance, which carries that level's uncertainty (1000 m while provisional), is
  // capped at the barometer's own noise (baro_default_stddev_m): a provisional level
  // had made the barometer worthless to the filter until the reference was set.
  nav::BaroAltitude b;
  b.t_s = msg->header.stamp.toSec();
  b.altitude_msl_m = msg->altitude_relative_m;
  const double noise_m2 = cfg_.baro_default_stddev_m * cfg_.baro_default_stddev_m;
  b.variance_m2 = msg->altitude_msl_variance_m2 > 0.0 ? std::min(msg->altitude_msl_variance_m2, noise_m2) : -1.0;
  last_baro_t_s_ = b.t_s;
  const nav::InputResult r = nav_->addBaro(b);
  if (r == nav::InputResult::kResetBaroReacquired) {
    ROS_WARN("navigation: baro input gated %d times in a row: offset re-seeded from the current height (%llu so far)",
             cfg_.baro_reacquire_after_rejections,
             static_cast<unsigned long long>(nav_->counters().get(nav::Sensor::kBaro, r)));
  }
  warnRejected(nav::Sensor::kBaro, r);
}

bool NavigationRos::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  ROS_INFO("navigation: reset requested");
  nav_->reset();
  naive_start_t_s_ = -1.0;
  last_publish_stamp_ = ros::Time();
  return true;
}

void NavigationRos::publish(const ros::Time& stamp) {
  const nav::NavOutput o = nav_->output();
  const nav::Mat3 R = o.state.orientation.toRotationMatrix();

  // Pose covariance in the world frame: position and the attitude error about the map
  // axes (the filter keeps it about the body axes: rotate with R).
  Eigen::Matrix<double, 6, 6> T = Eigen::Matrix<double, 6, 6>::Zero();
  T.block<3, 3>(0, 0).setIdentity();
  T.block<3, 3>(3, 3) = R;
  Eigen::Matrix<double, 6, 6> P6;
  P6.block<3, 3>(0, 0) = o.covariance.block<3, 3>(0, 0);
  P6.block<3, 3>(0, 3) = o.covariance.block<3, 3>(0, 6);
  P6.block<3, 3>(3, 0) = o.covariance.block<3, 3>(6, 0);
  P6.block<3, 3>(3, 3) = o.covariance.block<3, 3>(6, 6);
  const Eigen::Matrix<double, 6, 6> pose_cov = T * P6 * T.transpose();
  // Twist in base_link: v_body = R' v; angular rate = gyro - bias (its noise + bias var).
  const nav::Mat3 vel_cov = R.transpose() * o.covariance.block<3, 3>(3, 3) * R;
  const double gyro_var = cfg_.process_noise.gyro_noise_density_rps_rthz * cfg_.process_noise.gyro_noise_density_rps_rthz * 400.0;
  const nav::Mat3 rate_cov = o.covariance.block<3, 3>(9, 9) + nav::Mat3::Identity() * gyro_var;

  // Shared pointers: in a nodelet manager the subscribers in the same process get the
  // message itself (publish(const M&) always serialises). Nothing changes after publish().
  const nav_msgs::Odometry::Ptr odom_msg = boost::make_shared<nav_msgs::Odometry>();
  nav_msgs::Odometry& odom = *odom_msg;
  odom.header.stamp = stamp;
  odom.header.frame_id = publish_map_odom_ ? map_frame_ : odom_frame_;
  odom.child_frame_id = base_frame_;
  const nav::Vec3 v_body = R.transpose() * o.state.velocity_mps;
  odom.twist.twist.linear.x = v_body.x();
  odom.twist.twist.linear.y = v_body.y();
  odom.twist.twist.linear.z = v_body.z();
  odom.twist.twist.angular.x = o.angular_rate_body_rps.x();
  odom.twist.twist.angular.y = o.angular_rate_body_rps.y();
  odom.twist.twist.angular.z = o.angular_rate_body_rps.z();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      odom.twist.covariance[6 * r + c] = vel_cov(r, c);
      odom.twist.covariance[6 * (r + 3) + c + 3] = rate_cov(r, c);
    }
  }

  const nav_msgs::Odometry::Ptr naive_msg = boost::make_shared<nav_msgs::Odometry>(odom);
  nav_msgs::Odometry& naive = *naive_msg;
  naive.header.frame_id = map_frame_;
  fillPose(o.naive_position_m, o.naive_orientation, naive.pose.pose);
  const nav::Vec3 nv_body = R.transpose() * o.naive_velocity_mps;
  naive.twist.twist.linear.x = nv_body.x();
  naive.twist.twist.linear.y = nv_body.y();
  naive.twist.twist.linear.z = nv_body.z();
  naiveCovariance(naive_start_t_s_ >= 0.0 ? stamp.toSec() - naive_start_t_s_ : 0.0, naive.pose.covariance,
                  naive.twist.covariance);

  if (naive_mode_) {
    odom.pose = naive.pose;
    odom.twist = naive.twist;
    odom.header.frame_id = map_frame_;
  } else if (publish_map_odom_) {
    fillPose(o.state.position_m, o.state.orientation, odom.pose.pose);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) odom.pose.covariance[6 * r + c] = pose_cov(r, c);
  } else {
    // Only odom -> base_link: the continuous pose is the one published.
    fillPose(o.odom_position_m, o.odom_orientation, odom.pose.pose);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) odom.pose.covariance[6 * r + c] = pose_cov(r, c);
  }
  odom_pub_.publish(odom_msg);
  naive_pub_.publish(naive_msg);
  if (!naive_mode_) publishAcceleration(o, stamp);

  if (publish_tf_) {
    const tf2_msgs::TFMessage::Ptr tf_msg = boost::make_shared<tf2_msgs::TFMessage>();
    std::vector<geometry_msgs::TransformStamped>& tfs = tf_msg->transforms;
    if (publish_map_odom_) {
      tfs.push_back(toTransform(o.map_from_odom_translation, o.map_from_odom_rotation, stamp, map_frame_, odom_frame_));
    }
    tfs.push_back(toTransform(o.odom_position_m, o.odom_orientation, stamp, odom_frame_, base_frame_));
    tf_pub_.publish(tf_msg);
  }

  const sensor_msgs::NavSatFix::Ptr fix_msg = boost::make_shared<sensor_msgs::NavSatFix>();
  sensor_msgs::NavSatFix& fix = *fix_msg;
  fix.header.stamp = stamp;
  fix.header.frame_id = base_frame_;
  fix.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  fix.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  nav_->datum().toGeodetic(o.state.position_m, &fix.latitude, &fix.longitude, &fix.altitude);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) fix.position_covariance[3 * r + c] = o.covariance(r, c);
  fix.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN;
  fix_pub_.publish(fix_msg);
  diagnostics_.update();
}

bool NavigationRos::publishAcceleration(const nav::NavOutput& o, const ros::Time& stamp) {
  // The sample's white noise: density^2 times the IMU rate.
  const double density = cfg_.process_noise.accel_noise_density_mps2_rthz;
  const double noise_var = o.imu_dt_s > 0.0 ? density * density / o.imu_dt_s : 0.0;
  const nav::Vec3 a = o.linearAccelerationBody();
  const nav::Mat3 C = o.linearAccelerationCovariance(noise_var);
  if (!a.allFinite() || !C.allFinite()) {
    ++accel_not_finite_;
    ROS_WARN_THROTTLE(5.0, "navigation: acceleration not finite, accel/filtered not published (%llu so far)",
                      static_cast<unsigned long long>(accel_not_finite_));
    return false;
  }
  const geometry_msgs::AccelWithCovarianceStamped::Ptr msg = boost::make_shared<geometry_msgs::AccelWithCovarianceStamped>();
  msg->header.stamp = stamp;
  msg->header.frame_id = base_frame_;
  msg->accel.accel.linear.x = a.x();
  msg->accel.accel.linear.y = a.y();
  msg->accel.accel.linear.z = a.z();
  // Angular acceleration is not estimated: zero, with its covariance, as robot_localization leaves it.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) msg->accel.covariance[6 * r + c] = C(r, c);
  accel_pub_.publish(msg);
  ++accel_published_;
  return true;
}

namespace {
constexpr double kInputSilentS = 2.0;  // s of data time without barometer / magnetometer: said
}  // namespace

void NavigationRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const nav::InputCounters& c = nav_->counters();
  const double gps_age = nav_->lastGpsTime() >= 0.0 ? nav_->lastImuTime() - nav_->lastGpsTime() : -1.0;
  if (!nav_->running()) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, nav::toString(nav_->phase()));
  } else {
    // What runs without which input (by the data's time: a bag at any rate says the same).
    std::string warn;
    auto add = [&](const std::string& w) { warn += (warn.empty() ? "" : "; ") + w; };
    char b[100];
    if (gps_age > 5.0) {
      std::snprintf(b, sizeof b, "dead reckoning: no GPS for %.1f s", gps_age);
      add(b);
    }
    const double baro_silent_s = last_baro_t_s_ >= 0.0 ? nav_->lastImuTime() - last_baro_t_s_ : 0.0;
    if (baro_silent_s > kInputSilentS) {
      std::snprintf(b, sizeof b, "no barometer for %.1f s: height from the GPS alone", baro_silent_s);
      add(b);
    }
    const double mag_silent_s = last_mag_t_s_ >= 0.0 ? nav_->lastImuTime() - last_mag_t_s_ : 0.0;
    if (mag_silent_s > kInputSilentS) {
      std::snprintf(b, sizeof b, "no magnetometer for %.1f s: heading from the GPS course", mag_silent_s);
      add(b);
    }
    if (warn.empty()) stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
    else stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, warn);
  }
  stat.add("phase", nav::toString(nav_->phase()));
  stat.add("mode", naive_mode_ ? "naive" : "eskf");
  stat.add("magnetometer readings without a transform", mag_no_transform_);
  stat.add("gps age s", gps_age);
  stat.add("position sigma m", std::sqrt(std::max(0.0, nav_->filter().covariance().block<3, 3>(0, 0).trace())));
  stat.add("covariance trace", nav_->filter().covariance().trace());
  stat.add("resets", nav_->resetCount());
  stat.add("history entries", nav_->historySize());
  stat.add("gps mahalanobis^2 (last)", nav_->lastGpsMahalanobis2());
  for (int s = 0; s < nav::kSensorCount; ++s) {
    const nav::Sensor sensor = static_cast<nav::Sensor>(s);
    stat.add(std::string(nav::toString(sensor)) + " accepted", c.get(sensor, nav::InputResult::kAccepted));
    stat.add(std::string(nav::toString(sensor)) + " rejected", c.rejected(sensor));
  }
  stat.add("gps gated", c.get(nav::Sensor::kGpsFix, nav::InputResult::kRejectedGate));
  stat.add("gps re-acquired", c.get(nav::Sensor::kGpsFix, nav::InputResult::kResetGpsReacquired));
  stat.add("baro gated", c.get(nav::Sensor::kBaro, nav::InputResult::kRejectedGate));
  stat.add("baro re-acquired", c.get(nav::Sensor::kBaro, nav::InputResult::kResetBaroReacquired));
  stat.add("geoid separation source", geoid_source_);
  stat.add("geoid separation m", std::isfinite(geoid_separation_m_) ? std::to_string(geoid_separation_m_) : "unknown");
  stat.add("level from", nav_->takeoffLevelUsed() ? "take-off altitude"
                         : nav_->levelSet()       ? "GPS (set)"
                                                  : "GPS (averaging)");
  stat.add("imu not finite", c.get(nav::Sensor::kImu, nav::InputResult::kRejectedNotFinite));
  stat.add("imu out of order", c.get(nav::Sensor::kImu, nav::InputResult::kRejectedOutOfOrder));
  stat.add("imu gaps bridged", c.get(nav::Sensor::kImu, nav::InputResult::kGapBridged));
  stat.add("time jumps back", c.get(nav::Sensor::kImu, nav::InputResult::kResetTimeJumpBack));
  stat.add("gps gate (chi-square, 3 dof)", nav_->gateThreshold(3));
  stat.add("control requests accepted", control_accepted_);
  stat.add("control requests refused", control_refused_);
  stat.add("control last answer", control_last_);
  stat.add("attitude offered on imu/data_nav", offering_);
  stat.add("attitude offers", attitude_offers_);
  stat.add("accel/filtered published", accel_published_);
  stat.add("accel/filtered not finite", accel_not_finite_);
}

// ---------------------------------------------------------------------------------------
// Control from outside: set pose, set datum, dynamic_reconfigure (README "Services").

void NavigationRos::advertiseControl() {
  set_pose_srv_ = pnh_.advertiseService("set_pose", &NavigationRos::onSetPose, this);
  set_datum_srv_ = pnh_.advertiseService("set_datum", &NavigationRos::onSetDatum, this);
  // robot_localization's topic of the same name and type.
  set_pose_sub_ = nh_.subscribe("set_pose", 5, &NavigationRos::onSetPoseTopic, this);
  // The server reads every tunable ~<param> at start; the node's values (code defaults,
  // YAML, checks) are pushed into it first, so its first callback changes nothing.
  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<NavigationConfig>>(reconfigure_mutex_, pnh_);
  dynamic_reconfigure::Config values;
  nav::visitTunables(cfg_, [&](const char* name, auto& ref) {
    dynamic_reconfigure::ConfigTools::appendParameter(values, name, ref);
  });
  NavigationConfig current = NavigationConfig::__getDefault__();
  current.__fromMessage__(values);
  reconfigure_server_->updateConfig(current);
  reconfigure_server_->setCallback([this](NavigationConfig& c, uint32_t level) { onReconfigure(c, level); });
}

void NavigationRos::onReconfigure(NavigationConfig& config, uint32_t) {
  for (const auto& d : NavigationConfig::__getParamDescriptions__()) {
    boost::any value;
    d->getValue(config, value);
    nav::visitTunables(cfg_, [&](const char* name, auto& ref) {
      if (d->name == name) ref = boost::any_cast<std::decay_t<decltype(ref)>>(value);
    });
  }
  nav_->setConfig(cfg_);
  ROS_INFO("navigation: reconfigured (gate probability %.6f, GPS floors %.2f/%.2f m, baro floor %.2f m)",
           cfg_.gate_probability, cfg_.gps_horizontal_stddev_floor_m, cfg_.gps_vertical_stddev_floor_m,
           cfg_.baro_stddev_floor_m);
}

nav::ControlResult NavigationRos::setPose(const geometry_msgs::PoseWithCovarianceStamped& msg, bool keep_velocity) {
  nav::ControlResult refused;
  const std::string world = publish_map_odom_ ? map_frame_ : odom_frame_;
  const std::string& frame = msg.header.frame_id;
  if (frame.empty()) {
    refused.message = "frame_id empty: give " + world + " or a frame tf can transform into it";
    return refused;
  }
  // world <- frame: identity in the world frame itself, else from tf (latest).
  nav::Quat q_wf = nav::Quat::Identity();
  nav::Vec3 t_wf = nav::Vec3::Zero();
  if (frame != world) {
    try {
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(world, frame, ros::Time(0));
      const auto& r = t.transform.rotation;
      q_wf = nav::Quat(r.w, r.x, r.y, r.z).normalized();
      t_wf = nav::Vec3(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
    } catch (const tf2::TransformException& e) {
      refused.message = "frame " + frame + " is not " + world + " and tf cannot transform it: " + e.what();
      return refused;
    }
  }
  const auto& p = msg.pose.pose.position;
  const auto& q = msg.pose.pose.orientation;
  nav::PoseRequest r;
  r.position_m = q_wf * nav::Vec3(p.x, p.y, p.z) + t_wf;
  r.orientation = q_wf * nav::Quat(q.w, q.x, q.y, q.z);
  // Position and rotation covariance turn with the frame.
  nav::Mat6 C, T = nav::Mat6::Zero();
  for (int i = 0; i < 36; ++i) C(i / 6, i % 6) = msg.pose.covariance[i];
  T.block<3, 3>(0, 0) = T.block<3, 3>(3, 3) = q_wf.toRotationMatrix();
  r.covariance = T * C * T.transpose();
  r.keep_velocity = keep_velocity;
  const std::string bad = nav::checkCovariance(C);  // before the turn: the sender's matrix
  if (!bad.empty()) {
    refused.message = bad;
    return refused;
  }
  nav::ControlResult res = nav_->setPose(r);
  if (res.ok) {
    tf_buffer_.clear();  // the old map -> odom no longer holds
    naive_start_t_s_ = nav_->lastImuTime();
    last_publish_stamp_ = ros::Time();
    res.message += " in " + world + (frame != world ? " (from " + frame + ")" : "");
  }
  return res;
}

bool NavigationRos::onSetPose(imu_stack_msgs::SetPose::Request& req, imu_stack_msgs::SetPose::Response& res) {
  const nav::ControlResult r = setPose(req.pose, req.keep_velocity);
  res.success = r.ok;
  res.message = r.message;
  ++(r.ok ? control_accepted_ : control_refused_);
  control_last_ = "set_pose: " + r.message;
  if (r.ok) {
    ROS_INFO("navigation: set_pose: %s", r.message.c_str());
  } else {
    ROS_WARN("navigation: set_pose refused: %s", r.message.c_str());
  }
  return true;
}

void NavigationRos::onSetPoseTopic(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  imu_stack_msgs::SetPose::Request req;
  imu_stack_msgs::SetPose::Response res;
  req.pose = *msg;
  onSetPose(req, res);
}

bool NavigationRos::onSetDatum(imu_stack_msgs::SetDatum::Request& req, imu_stack_msgs::SetDatum::Response& res) {
  const nav::ControlResult r = nav_->setDatum(req.latitude_deg, req.longitude_deg, req.altitude_m);
  res.success = r.ok;
  res.message = r.message;
  ++(r.ok ? control_accepted_ : control_refused_);
  control_last_ = "set_datum: " + r.message;
  if (r.ok) {
    cfg_ = nav_->config();  // the datum is the configured one from now on
    tf_buffer_.clear();
    last_publish_stamp_ = ros::Time();
    ROS_INFO("navigation: set_datum: %s", r.message.c_str());
  } else {
    ROS_WARN("navigation: set_datum refused: %s", r.message.c_str());
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// The GPS-aided attitude offered to imu/data (README "GPS-aided attitude").

void NavigationRos::loadAttitudeOfferParameters() {
  pnh_.param("publish_aided_attitude", offer_attitude_, true);
  pnh_.param("aided_attitude_max_gps_age_s", offer_gate_.max_gps_age_s, offer_gate_.max_gps_age_s);
  pnh_.param("aided_attitude_max_stddev_rad", offer_gate_.max_stddev_rad, 0.1);
  if (!offer_attitude_) return;
  // No feedback loop: the AHRS puts this attitude on imu/data, so a filter that fuses
  // imu/data's orientation must not offer it (it would fuse its own attitude back).
  if (cfg_.use_orientation && nh_.resolveName(imu_topic_) == nh_.resolveName("imu/data")) {
    ROS_WARN("navigation: ~imu_topic is imu/data and ~use_orientation is on, so the attitude is not offered on "
             "imu/data_nav (it would come back through imu/data); set ~imu_topic imu/data_ahrs to fuse the AHRS "
             "alone and keep imu/data GPS-aided");
    offer_attitude_ = false;
  }
}

void NavigationRos::offerAttitude(const sensor_msgs::Imu& imu) {
  if (!offer_attitude_) return;
  const nav::NavOutput o = nav_->output();
  const nav::Mat3 P = o.attitudeCovarianceWorld();
  const double t = nav_->lastImuTime();
  const bool offered = o.state.orientation.coeffs().allFinite() && attitudeOffered(offer_gate_, t, nav_->lastGpsTime(), P);
  if (offered != offering_) {
    if (offered) {
      ROS_INFO("navigation: GPS-aided: offering the attitude on imu/data_nav");
    } else {
      ROS_WARN("navigation: attitude no longer offered on imu/data_nav (%s)",
               nav_->lastGpsTime() < 0 || t - nav_->lastGpsTime() > offer_gate_.max_gps_age_s
                   ? "no GPS fix accepted within ~aided_attitude_max_gps_age_s"
                   : "attitude sigma above ~aided_attitude_max_stddev_rad");
    }
    offering_ = offered;
  }
  if (!offered) return;
  // The IMU frame's attitude: world <- base <- imu; its error about the world axes is the body's.
  const nav::Quat q_imu = (o.state.orientation * cfg_.body_from_imu).normalized();
  const nav::Mat3 imu_from_body = cfg_.body_from_imu.conjugate().toRotationMatrix();
  const nav::Vec3 rate_imu = imu_from_body * o.angular_rate_body_rps;
  const double gyro_var = cfg_.process_noise.gyro_noise_density_rps_rthz * cfg_.process_noise.gyro_noise_density_rps_rthz * 400.0;
  const nav::Mat3 rate_cov = imu_from_body * o.covariance.block<3, 3>(9, 9) * imu_from_body.transpose() +
                             nav::Mat3::Identity() * gyro_var;
  const sensor_msgs::Imu::Ptr msg = boost::make_shared<sensor_msgs::Imu>(imu);
  msg->orientation.w = q_imu.w();
  msg->orientation.x = q_imu.x();
  msg->orientation.y = q_imu.y();
  msg->orientation.z = q_imu.z();
  msg->angular_velocity.x = rate_imu.x();
  msg->angular_velocity.y = rate_imu.y();
  msg->angular_velocity.z = rate_imu.z();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      msg->orientation_covariance[3 * r + c] = 0.5 * (P(r, c) + P(c, r));
      msg->angular_velocity_covariance[3 * r + c] = 0.5 * (rate_cov(r, c) + rate_cov(c, r));
    }
  }
  attitude_pub_.publish(msg);
  ++attitude_offers_;
}

}  // namespace imu_fusion
