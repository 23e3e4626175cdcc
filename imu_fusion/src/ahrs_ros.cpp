#include "ahrs_ros.h"

#include <algorithm>
#include <cmath>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

namespace imu_fusion {

using orientation::Euler;
using orientation::Quat;
using orientation::Vec3;

namespace {

constexpr std::size_t kMaxPendingMag = 64;
constexpr std::size_t kHistory = 256;  // IMU samples of orientation history

bool finite3(double x, double y, double z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }

// FLU body -> FRD body (REP 103 NED convention): 180 deg about x.
const Quat<double> kFluToFrd(0, 1, 0, 0);
// ENU world -> NED world: x_ned = y_enu, y_ned = x_enu, z_ned = -z_enu (180 deg about (1,1,0)/sqrt 2).
const Quat<double> kEnuToNed(0, 0.70710678118654752, 0.70710678118654752, 0);

}  // namespace

AhrsRos::AhrsRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
  pnh_.param<std::string>("fixed_frame", fixed_frame_, "odom");
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("use_mag", use_mag_, true);
  pnh_.param("declination", declination_rad_, 0.0);
  pnh_.param("yaw_offset", yaw_offset_rad_, 0.0);
  pnh_.param("orientation_stddev", orientation_stddev_, 0.0);
  std::string world;
  pnh_.param<std::string>("world_frame", world, "enu");
  if (world == "enu") world_ = World::kEnu;
  else if (world == "ned") world_ = World::kNed;
  else if (world == "nwu") world_ = World::kNwu;
  else {
    ROS_ERROR("ahrs: ~world_frame '%s' is not enu, ned or nwu; using enu", world.c_str());
    world_ = World::kEnu;
  }
  if (world_ == World::kNed) fixed_frame_ += "_ned";

  std::string filter_name;
  pnh_.param<std::string>("filter", filter_name, orientation::defaultOrientationFilterName());
  filter_ = orientation::makeOrientationFilter(filter_name);
  if (!filter_) {
    ROS_ERROR("ahrs: unknown ~filter '%s'; using %s", filter_name.c_str(), orientation::defaultOrientationFilterName());
    filter_ = orientation::makeOrientationFilter(orientation::defaultOrientationFilterName());
    pnh_.setParam("filter", std::string(orientation::defaultOrientationFilterName()));
  }
  ROS_INFO("ahrs: filter %s, world %s, fixed frame %s", filter_->name().c_str(), world.c_str(), fixed_frame_.c_str());

  // The reconfigure server reads every ~<param> from the parameter server at start and
  // calls reconfigure() with the full set; later changes arrive the same way.
  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<OrientationConfig>>(mutex_, pnh_);
  reconfigure_server_->setCallback(
      [this](OrientationConfig& c, uint32_t level) { reconfigure(c, level); });

  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 1000);
  rpy_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("imu/rpy", 100);
  // Large queues: a bag replayed faster than real time must not lose samples.
  imu_sub_ = nh_.subscribe("imu/data_raw", 2000, &AhrsRos::imuCallback, this, ros::TransportHints().tcpNoDelay());
  if (use_mag_) mag_sub_ = nh_.subscribe("imu/mag", 2000, &AhrsRos::magCallback, this, ros::TransportHints().tcpNoDelay());
  vel_sub_ = nh_.subscribe("gps/vel", 20, &AhrsRos::velCallback, this);
}

void AhrsRos::reconfigure(OrientationConfig& config, uint32_t) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  if (config.filter != filter_->name()) {
    auto f = orientation::makeOrientationFilter(config.filter);
    if (f) {
      ROS_INFO("ahrs: switching filter %s -> %s (reset)", filter_->name().c_str(), config.filter.c_str());
      filter_ = std::move(f);
      started_ = false;
    } else {
      ROS_ERROR("ahrs: unknown filter '%s' ignored", config.filter.c_str());
      config.filter = filter_->name();
    }
  }
  config_ = config;
  have_config_ = true;
  applyConfig(config);
}

void AhrsRos::applyConfig(const OrientationConfig& config) {
  // Every double parameter of the config goes to the filter; a filter ignores the
  // parameters it does not have.
  for (const auto& d : OrientationConfig::__getParamDescriptions__()) {
    if (d->type != "double") continue;
    boost::any value;
    d->getValue(config, value);
    filter_->setParam(d->name, boost::any_cast<double>(value));
  }
}

void AhrsRos::resetFilter(const std::string& why) {
  ROS_WARN("ahrs: %s: resetting the orientation filter", why.c_str());
  filter_->reset();
  started_ = false;
  pending_mag_.clear();
  history_.clear();
}

void AhrsRos::imuCallback(const sensor_msgs::Imu::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  const auto& w = msg->angular_velocity;
  const auto& a = msg->linear_acceleration;
  if (!finite3(w.x, w.y, w.z) || !finite3(a.x, a.y, a.z)) {
    ROS_WARN_THROTTLE(5.0, "ahrs: dropping imu/data_raw message with NaN/Inf values");
    return;
  }
  const ros::Time stamp = msg->header.stamp;
  if (started_ && stamp < last_stamp_) {
    resetFilter("time jumped backwards by " + std::to_string((last_stamp_ - stamp).toSec()) + " s");
  }
  const double gyr[3] = {w.x, w.y, w.z};
  const double acc[3] = {a.x, a.y, a.z};
  double dt = 0;
  if (started_) {
    dt = (stamp - last_stamp_).toSec();
    if (dt <= 0) {
      ROS_WARN_THROTTLE(5.0, "ahrs: imu/data_raw stamp did not advance; sample skipped");
      return;
    }
  } else {
    dt = 0.01;  // only used to initialise from this first valid sample
  }
  filter_->update(gyr, acc, dt);
  if (!filter_->initialised()) return;  // waits for a usable accelerometer sample
  started_ = true;
  last_stamp_ = stamp;
  history_.emplace_back(stamp, filter_->quaternion());
  if (history_.size() > kHistory) history_.pop_front();
  while (!pending_mag_.empty() && pending_mag_.front().stamp <= stamp) {
    filter_->updateMag(pending_mag_.front().m);
    pending_mag_.pop_front();
  }
  const Vec3<double> bias = filter_->gyroBias();
  publish(*msg, Vec3<double>(w.x - bias.x, w.y - bias.y, w.z - bias.z));
}

void AhrsRos::magCallback(const sensor_msgs::MagneticField::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  const auto& m = msg->magnetic_field;
  if (!finite3(m.x, m.y, m.z)) {
    ROS_WARN_THROTTLE(5.0, "ahrs: dropping imu/mag message with NaN/Inf values");
    return;
  }
  const double mag[3] = {m.x, m.y, m.z};
  if (!started_ || msg->header.stamp > last_stamp_) {
    // Ahead of the IMU stream (or before the first sample): applied right after the IMU
    // sample of the same time. Bounded: a magnetometer without an IMU stream keeps only
    // its newest readings.
    PendingMag p;
    p.stamp = msg->header.stamp;
    std::copy(mag, mag + 3, p.m);
    pending_mag_.push_back(p);
    if (pending_mag_.size() > kMaxPendingMag) pending_mag_.pop_front();
    return;
  }
  // Late: find the orientation at the reading's stamp and carry the reading over the
  // rotation since then.
  const ros::Time ts = msg->header.stamp;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->first > ts) continue;
    if (it == history_.rbegin()) break;  // measured at the latest sample: nothing to do
    const Vec3<double> m_world = it->second.rotate(Vec3<double>(mag[0], mag[1], mag[2]));
    const Vec3<double> m_now = filter_->quaternion().rotateInverse(m_world);
    const double moved[3] = {m_now.x, m_now.y, m_now.z};
    filter_->updateMag(moved);
    return;
  }
  filter_->updateMag(mag);
}

void AhrsRos::velCallback(const geometry_msgs::TwistStamped::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  const auto& v = msg->twist.linear;
  if (!finite3(v.x, v.y, v.z) || !started_) return;
  // Forward speed: the ENU velocity along the sensor's x axis (magnetic ENU is close
  // enough for a projection).
  const Vec3<double> x_world = filter_->quaternion().rotate(Vec3<double>(1, 0, 0));
  filter_->setForwardSpeed(v.x * x_world.x + v.y * x_world.y + v.z * x_world.z);
}

Quat<double> AhrsRos::outputOrientation() const {
  // The filter's ENU is magnetic; true ENU yaw = magnetic yaw - declination (east
  // positive), then the configured yaw offset is added.
  Quat<double> q = Quat<double>::aboutZ(yaw_offset_rad_ - declination_rad_) * filter_->quaternion();
  switch (world_) {
    case World::kEnu: break;
    case World::kNwu: q = orientation::nwuFromEnu(q); break;
    case World::kNed: q = kEnuToNed * q * kFluToFrd; break;
  }
  return q.normalized();
}

void AhrsRos::publish(const sensor_msgs::Imu& in, const Vec3<double>& gyr) {
  sensor_msgs::Imu out = in;
  Vec3<double> w = gyr;
  Vec3<double> a(in.linear_acceleration.x, in.linear_acceleration.y, in.linear_acceleration.z);
  if (world_ == World::kNed) {
    // FRD body: y and z flip; the frame is renamed per REP 145.
    w = Vec3<double>(w.x, -w.y, -w.z);
    a = Vec3<double>(a.x, -a.y, -a.z);
    out.header.frame_id += "_ned";
  }
  const Quat<double> q = outputOrientation();
  out.orientation.w = q.w;
  out.orientation.x = q.x;
  out.orientation.y = q.y;
  out.orientation.z = q.z;
  const double tilt = orientation_stddev_ > 0 ? orientation_stddev_ : filter_->tiltStd();
  const double heading = orientation_stddev_ > 0 ? orientation_stddev_ : filter_->headingStd();
  out.orientation_covariance = {tilt * tilt, 0, 0, 0, tilt * tilt, 0, 0, 0, heading * heading};
  out.angular_velocity.x = w.x;
  out.angular_velocity.y = w.y;
  out.angular_velocity.z = w.z;
  out.linear_acceleration.x = a.x;
  out.linear_acceleration.y = a.y;
  out.linear_acceleration.z = a.z;
  imu_pub_.publish(out);

  geometry_msgs::Vector3Stamped rpy;
  rpy.header = out.header;
  const Euler<double> e = orientation::eulerFromQuat(q);
  rpy.vector.x = e.roll_rad;
  rpy.vector.y = e.pitch_rad;
  rpy.vector.z = e.yaw_rad;
  rpy_pub_.publish(rpy);

  if (!publish_tf_) return;
  geometry_msgs::TransformStamped t;
  t.header.stamp = out.header.stamp;
  t.header.frame_id = fixed_frame_;
  tf2::Transform world_sensor(tf2::Quaternion(q.x, q.y, q.z, q.w));
  std::string child = out.header.frame_id;
  if (!base_frame_.empty() && base_frame_ != child) {
    // Publish the base instead: fixed->base = fixed->sensor * sensor->base (the static
    // base_link -> imu_link transform), rotation only.
    try {
      const geometry_msgs::TransformStamped sb = tf_buffer_.lookupTransform(child, base_frame_, ros::Time(0));
      tf2::Transform sensor_base;
      tf2::fromMsg(sb.transform, sensor_base);
      tf2::Transform world_base = world_sensor * sensor_base;
      world_base.setOrigin(tf2::Vector3(0, 0, 0));
      world_sensor = world_base;
      child = base_frame_;
    } catch (const tf2::TransformException& ex) {
      ROS_WARN_THROTTLE(10.0, "ahrs: no transform %s -> %s (%s); publishing tf to %s", base_frame_.c_str(),
                        child.c_str(), ex.what(), child.c_str());
    }
  }
  t.child_frame_id = child;
  t.transform = tf2::toMsg(world_sensor);
  tf_broadcaster_.sendTransform(t);
}

}  // namespace imu_fusion
