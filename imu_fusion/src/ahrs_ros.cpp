#include "imu_fusion/ahrs_ros.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "imu_fusion/gravity.h"

namespace imu_fusion {

using orientation::Euler;
using orientation::Quat;
using orientation::Vec3;

namespace {

constexpr std::size_t kMaxPendingMag = 64;
constexpr std::size_t kHistory = 256;  // IMU samples of orientation history
// A magnetometer reading up to this much older than the first IMU sample after a
// (re)start is applied as if taken then (one magnetometer period of a 20 Hz sensor);
// older ones are stale, s.
constexpr double kMagMaxEarlyS = 0.05;
// Diagnostics: a clipped or rejected input within this wall time keeps the WARN, s.
constexpr double kWarnHoldS = 1.5;
constexpr double kDiagPeriodS = 1.0;
// Largest dip used for the heading error caused by a tilt error (tan 80 deg).
constexpr double kMaxTanDip = 5.67;

bool finite3(double x, double y, double z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }
bool zero3(double x, double y, double z) { return x == 0 && y == 0 && z == 0; }

// FLU body -> FRD body (REP 103 NED convention): 180 deg about x.
const Quat<double> kFluToFrd(0, 1, 0, 0);
// ENU world -> NED world: x_ned = y_enu, y_ned = x_enu, z_ned = -z_enu (180 deg about (1,1,0)/sqrt 2).
const Quat<double> kEnuToNed(0, 0.70710678118654752, 0.70710678118654752, 0);

}  // namespace

AhrsRos::AhrsRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_, nh, /*spin_thread=*/false),
      diagnostics_(nh, pnh, pnh.getNamespace()) {
  pnh_.param<std::string>("fixed_frame", fixed_frame_, "odom");
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("use_mag", use_mag_, true);
  pnh_.param("use_gps_speed", use_gps_speed_, true);
  pnh_.param("declination", declination_rad_, 0.0);
  pnh_.param("yaw_offset", yaw_offset_rad_, 0.0);
  pnh_.param("orientation_stddev", orientation_stddev_, 0.0);
  pnh_.param("accel_clip_mps2", accel_clip_mps2_, 150.0);
  pnh_.param("mag_reject_ratio", mag_reject_ratio_, 2.0);
  pnh_.param("mag_expected_norm", mag_expected_norm_, 0.0);
  pnh_.param("align_mag_wait_s", align_mag_wait_s_, 0.25);
  AidedAttitudeParams aided_params;
  pnh_.param("aided_attitude", aided_attitude_, true);
  pnh_.param("aided_timeout_s", aided_params.timeout_s, 0.5);
  pnh_.param("aided_blend_s", aided_params.blend_s, 2.0);
  if (!(aided_params.timeout_s > 0)) {
    ROS_ERROR("ahrs: ~aided_timeout_s must be > 0; using 0.5");
    aided_params.timeout_s = 0.5;
  }
  if (!(aided_params.blend_s >= 0)) {
    ROS_ERROR("ahrs: ~aided_blend_s must be >= 0; using 2.0");
    aided_params.blend_s = 2.0;
  }
  aided_.setParams(aided_params);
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

  acceptFormerParameterForms();
  // The reconfigure server reads every ~<param> from the parameter server at start and
  // calls reconfigure() with the full set; later changes arrive the same way.
  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<OrientationConfig>>(mutex_, pnh_);
  reconfigure_server_->setCallback(
      [this](OrientationConfig& c, uint32_t level) { reconfigure(c, level); });

  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 1000);
  ahrs_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data_ahrs", 1000);
  rpy_pub_ = nh_.advertise<geometry_msgs::Vector3Stamped>("imu/rpy", 100);
  // /tf as tf2_ros::TransformBroadcaster advertises it (absolute name, queue 100), but
  // published as a shared pointer (the broadcaster publishes by value).
  if (publish_tf_) tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
  // Large queues: a bag replayed faster than real time must not lose samples.
  imu_sub_ = nh_.subscribe("imu/data_raw", 2000, &AhrsRos::imuCallback, this, ros::TransportHints().tcpNoDelay());
  if (use_mag_) mag_sub_ = nh_.subscribe("imu/mag", 2000, &AhrsRos::magCallback, this, ros::TransportHints().tcpNoDelay());
  // The GPS speed feeds the coordinated-turn removal; false: airspeed_mps only (a
  // replay then depends on imu/data_raw alone, as test/replay/deterministic.yaml needs).
  if (use_gps_speed_) vel_sub_ = nh_.subscribe("gps/vel", 20, &AhrsRos::velCallback, this);
  if (aided_attitude_) {
    nav_sub_ = nh_.subscribe("imu/data_nav", 50, &AhrsRos::navCallback, this, ros::TransportHints().tcpNoDelay());
    ROS_INFO("ahrs: imu/data: the GPS-aided attitude of %s while offered (none for %.2f s: the AHRS alone), "
             "switches blended over %.1f s", nh_.resolveName("imu/data_nav").c_str(), aided_params.timeout_s,
             aided_params.blend_s);
  } else {
    ROS_INFO("ahrs: imu/data: the AHRS alone (~aided_attitude false)");
  }

  // Diagnostics on a wall timer: they go on while /clock stands still or jumps back
  // (diagnostic_updater's own rate check uses ros::Time and would stall after a loop).
  diagnostics_.setHardwareID("ahrs");
  diagnostics_.add("orientation filter", this, &AhrsRos::diagnose);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(kDiagPeriodS),
                                    [this](const ros::WallTimerEvent&) { diagnostics_.force_update(); });
}

void AhrsRos::reconfigure(OrientationConfig& config, uint32_t) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  if (config.filter != filter_->name()) {
    auto f = orientation::makeOrientationFilter(config.filter);
    if (f) {
      ROS_INFO("ahrs: switching filter %s -> %s (reset)", filter_->name().c_str(), config.filter.c_str());
      filter_ = std::move(f);
      started_ = false;
      aligned_ = false;
      heading_from_mag_ = false;
      history_.clear();
      aided_.reset();
      pending_nav_.reset();
    } else {
      ROS_ERROR("ahrs: unknown filter '%s' ignored", config.filter.c_str());
      config.filter = filter_->name();
    }
  }
  config_ = config;
  have_config_ = true;
  applyConfig(config);
}

// Parameters renamed or retyped since earlier releases: still read, with a warning.
// ~max_gap_s is the filters' max_dt_s (one time-step policy); booleans were 0/1 numbers.
void AhrsRos::acceptFormerParameterForms() {
  double gap_s;
  if (pnh_.getParam("max_gap_s", gap_s)) {
    if (pnh_.hasParam("max_dt_s")) {
      ROS_WARN("ahrs: ~max_gap_s is now ~max_dt_s; both are set: ~max_dt_s is used");
    } else {
      ROS_WARN("ahrs: ~max_gap_s is now ~max_dt_s (the filters' time-step policy): using %.3f s", gap_s);
      pnh_.setParam("max_dt_s", gap_s);
    }
  }
  for (const char* name : {"forward_accel_compensation", "mag_heading_only"}) {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(name, v)) continue;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeInt || v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
      const double number = v.getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(v) : static_cast<double>(v);
      const bool on = number > 0.5;
      ROS_WARN("ahrs: ~%s is a boolean now: read %g as %s", name, number, on ? "true" : "false");
      pnh_.setParam(name, on);
    }
  }
}

void AhrsRos::applyConfig(const OrientationConfig& config) {
  // Every number and boolean of the config goes to the filter (a boolean as 0/1); a
  // filter ignores the parameters it does not have.
  for (const auto& d : OrientationConfig::__getParamDescriptions__()) {
    if (d->type != "double" && d->type != "bool") continue;
    boost::any value;
    d->getValue(config, value);
    const double v = d->type == "bool" ? (boost::any_cast<bool>(value) ? 1.0 : 0.0) : boost::any_cast<double>(value);
    filter_->setParam(d->name, v);
    // The node's magnetometer monitor uses the same mag_* parameters as the filters.
    mag_params_.visit([&](const char* n, double& ref, const char*) {
      if (d->name == n) ref = v;
    });
  }
  // The stream's time-step policy is the filters' (input_gate.h).
  filter_->getParam("time_jump_back_s", &step_policy_.time_jump_back_s);
  filter_->getParam("max_dt_s", &step_policy_.max_dt_s);
}

void AhrsRos::resetFilter(const std::string& why, const ros::Time& stamp) {
  ROS_WARN("ahrs: %s: resetting the orientation filter (re-aligning from the accelerometer and magnetometer)",
           why.c_str());
  filter_->reset();
  started_ = false;
  aligned_ = false;
  heading_from_mag_ = false;
  history_.clear();
  // The corrections onto the aided attitude belong to the old orientation: start from
  // the AHRS alone; the next offer switches back (blended).
  aided_.reset();
  pending_nav_.reset();
  have_mag_stamp_ = false;
  // Readings of the old time line (far ahead of or behind the new stamp) are dropped;
  // those of the new one (they may overtake the IMU sample that tells of the jump) stay.
  pending_mag_.erase(std::remove_if(pending_mag_.begin(), pending_mag_.end(),
                                    [&](const PendingMag& p) {
                                      return std::fabs((p.stamp - stamp).toSec()) >= step_policy_.time_jump_back_s;
                                    }),
                     pending_mag_.end());
}

void AhrsRos::imuCallback(const sensor_msgs::Imu::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  last_imu_wall_ = ros::WallTime::now();
  const auto& w = msg->angular_velocity;
  const auto& a = msg->linear_acceleration;
  if (!finite3(w.x, w.y, w.z)) {
    ++count_.imu_non_finite;
    ROS_WARN_THROTTLE(5.0, "ahrs: dropping imu/data_raw message with a NaN/Inf angular velocity (%lu so far)",
                      count_.imu_non_finite);
    return;
  }
  ++count_.imu;
  imu_frame_ = msg->header.frame_id;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double acc[3] = {a.x, a.y, a.z};
  bool acc_usable = true;
  if (!finite3(a.x, a.y, a.z) || zero3(a.x, a.y, a.z)) {
    // The gyro is still good: it carries the orientation through this sample.
    ++count_.accel_invalid;
    acc_usable = false;
    ROS_WARN_THROTTLE(5.0, "ahrs: imu/data_raw acceleration NaN/Inf/zero: gyro only for this sample (%lu so far)",
                      count_.accel_invalid);
  } else if (accel_clip_mps2_ > 0 && (std::fabs(a.x) >= accel_clip_mps2_ || std::fabs(a.y) >= accel_clip_mps2_ ||
                                      std::fabs(a.z) >= accel_clip_mps2_)) {
    // An axis pinned at the sensor's range: the vector's direction is wrong, so it must
    // not tilt the estimate (the cores only reject readings above max_acc_mps2).
    ++count_.accel_clipped;
    acc_usable = false;
    last_clip_wall_ = last_imu_wall_;
    ROS_WARN_THROTTLE(5.0, "ahrs: accelerometer clipped (an axis at >= %.1f m/s^2, ~accel_clip_mps2): tilt "
                      "carried by the gyro (%lu samples so far)", accel_clip_mps2_, count_.accel_clipped);
  }
  if (!acc_usable) std::fill(acc, acc + 3, nan);
  const double gyr[3] = {w.x, w.y, w.z};
  const ros::Time stamp = msg->header.stamp;

  if (started_) {
    const double step = (stamp - last_stamp_).toSec();
    const orientation::StepAction action = orientation::classifyStep(step, step_policy_);
    if (action == orientation::StepAction::kResetJumpBack) {
      ++count_.resets_time_jump;
      char why[160];
      std::snprintf(why, sizeof why, "time jumped backwards by %.3f s (>= ~time_jump_back_s %.2f s)", -step,
                    step_policy_.time_jump_back_s);
      resetFilter(why, stamp);
    } else if (action == orientation::StepAction::kSkip) {
      // Out of order or repeated (two transports, a driver re-sending): the sample's
      // time has already been integrated; skipping it is exact, resetting would not be.
      if (step == 0) ++count_.duplicate; else ++count_.out_of_order;
      ROS_WARN_THROTTLE(5.0, "ahrs: imu/data_raw stamp did not advance (%.3f s behind the last one): sample "
                        "skipped (%lu out of order, %lu duplicate so far)", -step, count_.out_of_order,
                        count_.duplicate);
      return;
    } else if (action == orientation::StepAction::kResetGap) {
      // What the sensor did during the gap is unknown: one huge step would integrate
      // this sample's rate over it; re-aligning is honest.
      ++count_.resets_gap;
      char why[160];
      std::snprintf(why, sizeof why, "gap of %.3f s in imu/data_raw (> ~max_dt_s %.2f s)", step,
                    step_policy_.max_dt_s);
      resetFilter(why, stamp);
    }
  }

  if (!started_) {
    if (!acc_usable) return;  // the alignment needs a valid accelerometer sample
    filter_->update(gyr, acc, 0.01);  // dt unused by the initialising step
    if (!filter_->initialised()) return;
    started_ = true;
    aligned_ = !use_mag_;
    heading_from_mag_ = false;
    align_start_ = stamp;
    // Tilt error of a one-sample alignment: the accelerometer's noise (its reported
    // covariance) and its departure from g (acceleration other than gravity).
    double g = kStandardGravityMps2;
    filter_->getParam("gravity_mps2", &g);
    const double sigma_a = msg->linear_acceleration_covariance[0] > 0
                               ? std::sqrt(msg->linear_acceleration_covariance[0]) : 0.0;
    const double dev = std::fabs(std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z) - g);
    align_tilt_std_rad_ = std::atan2(std::hypot(sigma_a, dev), g);
    align_tan_dip_ = 0;
    if (!use_mag_) ++count_.align_tilt_only;
  } else {
    filter_->update(gyr, acc, (stamp - last_stamp_).toSec());
  }
  last_stamp_ = stamp;
  const Vec3<double> bias = filter_->gyroBias();
  // Raw rate, as the cores' own monitors use it ("moving" for the new-field test).
  last_gyr_rate_rad_s_ = Vec3<double>(w.x, w.y, w.z).norm();
  history_.emplace_back(stamp, filter_->quaternion());
  if (history_.size() > kHistory) history_.pop_front();

  // Magnetometer readings that waited for this sample, in stamp order.
  auto due = std::stable_partition(pending_mag_.begin(), pending_mag_.end(),
                                   [&](const PendingMag& p) { return p.stamp > stamp; });
  std::vector<PendingMag> ready(due, pending_mag_.end());
  pending_mag_.erase(due, pending_mag_.end());
  std::stable_sort(ready.begin(), ready.end(),
                   [](const PendingMag& x, const PendingMag& y) { return x.stamp < y.stamp; });
  for (PendingMag& p : ready) {
    double moved[3];
    if (!magIntoImuFrame(p.frame, p.m)) continue;
    if (carryMagToNow(p.m, p.stamp, moved)) applyMag(moved, p.stamp);
    else ++count_.mag_stale;
  }
  // An aided attitude that arrived before this sample's own processing.
  if (pending_nav_ && pending_nav_->header.stamp <= stamp) {
    const sensor_msgs::Imu::ConstPtr nav = pending_nav_;
    pending_nav_.reset();
    offerAided(*nav);
  }

  if (!aligned_) {
    if (heading_from_mag_) {
      aligned_ = true;
      ++count_.align_mag;
    } else if ((stamp - align_start_).toSec() >= align_mag_wait_s_) {
      aligned_ = true;
      ++count_.align_tilt_only;
      ROS_WARN("ahrs: no accepted imu/mag reading within %.2f s (~align_mag_wait_s) of the start: tilt-only "
               "alignment, yaw 0 with heading variance pi^2 until the magnetometer aligns it", align_mag_wait_s_);
    } else {
      return;  // nothing unaligned is ever published
    }
  }
  if (!filter_->quaternion().isFinite()) {
    resetFilter("non-finite filter state", stamp);
    return;
  }
  // imu/data passes the acceleration through: a NaN/Inf one must not reach the output
  // (the gyro has carried the orientation; the next sample is published again).
  if (!finite3(a.x, a.y, a.z)) return;
  publish(*msg, Vec3<double>(w.x - bias.x, w.y - bias.y, w.z - bias.z));
}

bool AhrsRos::carryMagToNow(const double* m, const ros::Time& ts, double* out) const {
  if (history_.empty()) return false;
  if (ts < history_.front().first) {
    if ((history_.front().first - ts).toSec() > kMagMaxEarlyS) return false;
    std::copy(m, m + 3, out);
    return true;
  }
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->first > ts) continue;
    if (it == history_.rbegin()) break;  // measured at the latest sample: nothing to do
    // The orientation at the reading's stamp and the rotation since then.
    const Vec3<double> m_world = it->second.rotate(Vec3<double>(m[0], m[1], m[2]));
    const Vec3<double> m_now = filter_->quaternion().rotateInverse(m_world);
    out[0] = m_now.x;
    out[1] = m_now.y;
    out[2] = m_now.z;
    return true;
  }
  std::copy(m, m + 3, out);
  return true;
}

void AhrsRos::applyMag(const double* mag, const ros::Time& stamp) {
  const Vec3<double> m(mag[0], mag[1], mag[2]);
  const double n = m.norm();
  if (!(n > 0) || !std::isfinite(n)) {
    ++count_.mag_invalid;
    return;
  }
  const double ref = mag_expected_norm_ > 0 ? mag_expected_norm_ : mag_monitor_.referenceNorm();
  last_mag_ratio_ = ref > 0 ? n / ref : 1.0;
  // Far from the field (a magnet on the sensor, a motor): never used, and never shown to
  // the monitor, so that it cannot adopt it as "a new place" either.
  if (mag_reject_ratio_ > 1 && ref > 0 && (n > mag_reject_ratio_ * ref || n * mag_reject_ratio_ < ref)) {
    ++count_.mag_disturbed;
    last_mag_reject_wall_ = ros::WallTime::now();
    ROS_WARN_THROTTLE(5.0, "ahrs: magnetometer field %.2f x the expected one (beyond ~mag_reject_ratio %.1f): "
                      "rejected, heading carried by the gyro (%lu readings so far)", last_mag_ratio_,
                      mag_reject_ratio_, count_.mag_disturbed);
    return;
  }
  const Vec3<double> me = filter_->quaternion().rotate(m);
  double dt = 0;
  if (have_mag_stamp_ && stamp > last_mag_stamp_) dt = std::min((stamp - last_mag_stamp_).toSec(), step_policy_.max_dt_s);
  last_mag_stamp_ = stamp;
  have_mag_stamp_ = true;
  const bool moving = last_gyr_rate_rad_s_ > mag_params_.mag_new_field_min_rate_rad_s;
  const double f = mag_monitor_.update(mag_params_, n, me.z / n, dt, moving);
  if (!(f > 0)) {
    ++count_.mag_disturbed;
    last_mag_reject_wall_ = ros::WallTime::now();
    ROS_WARN_THROTTLE(5.0, "ahrs: magnetometer disturbed (norm %.2f x the learned field, or its dip moved): "
                      "rejected, heading carried by the gyro (%lu readings so far)", last_mag_ratio_,
                      count_.mag_disturbed);
    return;
  }
  filter_->updateMag(mag);
  ++count_.mag_accepted;
  if (!heading_from_mag_) {
    heading_from_mag_ = true;
    const double horiz = std::hypot(me.x, me.y);
    align_tan_dip_ = horiz > 0 ? std::min(std::fabs(me.z) / horiz, kMaxTanDip) : kMaxTanDip;
  }
}

void AhrsRos::magCallback(const sensor_msgs::MagneticField::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  last_mag_wall_ = ros::WallTime::now();
  const auto& m = msg->magnetic_field;
  if (!finite3(m.x, m.y, m.z) || zero3(m.x, m.y, m.z)) {
    ++count_.mag_invalid;
    ROS_WARN_THROTTLE(5.0, "ahrs: dropping imu/mag message with NaN/Inf/zero values (%lu so far)",
                      count_.mag_invalid);
    return;
  }
  double mag[3] = {m.x, m.y, m.z};
  const ros::Time ts = msg->header.stamp;
  // Ahead of the IMU stream (or before the first sample): applied right after the IMU
  // sample of the same time. Far behind it (the clock jumped back and this reading
  // overtook the IMU sample that will say so): kept for the new time line. Bounded: a
  // magnetometer without an IMU stream keeps only its newest readings.
  if (!started_ || ts > last_stamp_ || (last_stamp_ - ts).toSec() >= step_policy_.time_jump_back_s) {
    PendingMag p;
    p.stamp = ts;
    std::copy(mag, mag + 3, p.m);
    p.frame = msg->header.frame_id;
    pending_mag_.push_back(p);
    if (pending_mag_.size() > kMaxPendingMag) pending_mag_.pop_front();
    return;
  }
  // Late: into the IMU's frame, then carried over the rotation since its stamp.
  if (!magIntoImuFrame(msg->header.frame_id, mag)) return;
  double moved[3];
  if (carryMagToNow(mag, ts, moved)) applyMag(moved, ts);
  else ++count_.mag_stale;
}

bool AhrsRos::magIntoImuFrame(const std::string& mag_frame, double* m) {
  // Same frame (or a sensor that names none): no rotation, no lookup.
  if (mag_frame.empty() || mag_frame == imu_frame_ || imu_frame_.empty()) return true;
  if (!have_mount_ || mount_imu_frame_ != imu_frame_ || mount_mag_frame_ != mag_frame) {
    // A rigid mounting: looked up once for this pair of frames, then kept.
    try {
      ++count_.mag_tf_lookups;
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(imu_frame_, mag_frame, ros::Time(0));
      tf2::fromMsg(t.transform.rotation, mount_);
      mount_.normalize();
      mount_imu_frame_ = imu_frame_;
      mount_mag_frame_ = mag_frame;
      have_mount_ = true;
      ROS_INFO("ahrs: imu/mag in %s: rotated into %s by tf before fusion", mag_frame.c_str(), imu_frame_.c_str());
    } catch (const tf2::TransformException& ex) {
      // Fusing the reading unrotated would turn the heading by the mounting: dropped.
      ++count_.mag_no_transform;
      last_mag_no_tf_wall_ = ros::WallTime::now();
      ROS_WARN_THROTTLE(5.0, "ahrs: no tf %s <- %s (%s): imu/mag reading dropped (%lu so far)", imu_frame_.c_str(),
                        mag_frame.c_str(), ex.what(), count_.mag_no_transform);
      return false;
    }
  }
  // m_imu = q_imu_mag m_mag q_imu_mag*.
  const tf2::Vector3 v = tf2::quatRotate(mount_, tf2::Vector3(m[0], m[1], m[2]));
  m[0] = v.x();
  m[1] = v.y();
  m[2] = v.z();
  return true;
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

Quat<double> AhrsRos::trueEnu(const Quat<double>& q_filter) const {
  // The filter's ENU is magnetic; true ENU yaw = magnetic yaw - declination (east
  // positive), then the configured yaw offset is added.
  return (Quat<double>::aboutZ(yaw_offset_rad_ - declination_rad_) * q_filter).normalized();
}

Quat<double> AhrsRos::toWorld(const Quat<double>& q_enu) const {
  switch (world_) {
    case World::kEnu: return q_enu;
    case World::kNwu: return orientation::nwuFromEnu(q_enu).normalized();
    case World::kNed: return (kEnuToNed * q_enu * kFluToFrd).normalized();
  }
  return q_enu;
}

Eigen::Matrix3d AhrsRos::covarianceToWorld(const Eigen::Matrix3d& P_enu) const {
  // World axes from ENU axes: NED (y, x, -z), NWU (y, -x, z).
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  if (world_ == World::kNed) M << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  if (world_ == World::kNwu) M << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  return M * P_enu * M.transpose();
}

Eigen::Matrix3d AhrsRos::ahrsCovariance() const {
  double tilt = orientation_stddev_ > 0 ? orientation_stddev_ : filter_->tiltStd();
  double heading = orientation_stddev_ > 0 ? orientation_stddev_ : filter_->headingStd();
  if (orientation_stddev_ <= 0 && (last_stamp_ - align_start_).toSec() < kAlignFloorS) {
    // Right after the alignment the filter's own figures assume a converged state; the
    // one-sample alignment is only as good as that sample (and a tilt error turns the
    // magnetometer heading by tan(dip) times as much).
    tilt = std::max(tilt, align_tilt_std_rad_);
    if (heading_from_mag_) heading = std::max(heading, std::hypot(filter_->headingStd(), align_tilt_std_rad_ * align_tan_dip_));
  }
  return Eigen::Vector3d(tilt * tilt, tilt * tilt, heading * heading).asDiagonal();
}

bool AhrsRos::ahrsOrientationAt(const ros::Time& ts, Quat<double>* q) const {
  if (history_.empty() || ts < history_.front().first || ts > history_.back().first) return false;
  auto after = std::lower_bound(history_.begin(), history_.end(), ts,
                                [](const std::pair<ros::Time, Quat<double>>& h, const ros::Time& t) { return h.first < t; });
  if (after->first == ts || after == history_.begin()) {
    *q = after->second;
    return true;
  }
  // Between two samples (an offer stamped by another clock): interpolated.
  const auto before = std::prev(after);
  const double s = (ts - before->first).toSec() / (after->first - before->first).toSec();
  const Eigen::Quaterniond a(before->second.w, before->second.x, before->second.y, before->second.z);
  const Eigen::Quaterniond b(after->second.w, after->second.x, after->second.y, after->second.z);
  const Eigen::Quaterniond m = a.slerp(s, b).normalized();
  *q = Quat<double>(m.w(), m.x(), m.y(), m.z());
  return true;
}

void AhrsRos::navCallback(const sensor_msgs::Imu::ConstPtr& msg) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  // Ahead of the AHRS (it arrived before the IMU sample of its stamp was processed):
  // offered right after that sample. Only the newest waits.
  if (!started_ || msg->header.stamp > last_stamp_) {
    pending_nav_ = msg;
    return;
  }
  offerAided(*msg);
}

void AhrsRos::offerAided(const sensor_msgs::Imu& msg) {
  const auto& o = msg.orientation;
  Eigen::Matrix3d P;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) P(r, c) = msg.orientation_covariance[3 * r + c];
  Quat<double> q_filter;
  if (!ahrsOrientationAt(msg.header.stamp, &q_filter)) {
    ++count_aided_.stale;
    ROS_WARN_THROTTLE(5.0, "ahrs: imu/data_nav stamped %.3f s outside the AHRS's last %zu samples: not used (%lu "
                      "so far)", (msg.header.stamp - last_stamp_).toSec(), history_.size(), count_aided_.stale);
    return;
  }
  const Quat<double> q_ahrs = trueEnu(q_filter);
  const AidedAttitude::Source before = aided_.source();
  const AidedAttitude::OfferResult r =
      aided_.offer(msg.header.stamp.toSec(), Eigen::Quaterniond(o.w, o.x, o.y, o.z), P,
                   Eigen::Quaterniond(q_ahrs.w, q_ahrs.x, q_ahrs.y, q_ahrs.z));
  if (r == AidedAttitude::OfferResult::kRejectedInvalid) {
    ++count_aided_.invalid;
    ROS_WARN_THROTTLE(5.0, "ahrs: imu/data_nav with a non-finite or non-unit orientation or an invalid covariance: "
                      "not used (%lu so far)", count_aided_.invalid);
    return;
  }
  if (r == AidedAttitude::OfferResult::kRejectedOutOfOrder) {
    ++count_aided_.out_of_order;
    return;
  }
  ++count_aided_.accepted;
  if (before != AidedAttitude::Source::kAided) {
    ROS_INFO("ahrs: imu/data: GPS-aided attitude from imu/data_nav (navigation filter), blended in over %.1f s",
             aided_.params().blend_s);
  }
}

void AhrsRos::publish(const sensor_msgs::Imu& in, const Vec3<double>& gyr) {
  // Shared pointers (imu/data, imu/rpy, tf): in a nodelet manager the subscribers in the
  // same process get the message itself, no serialisation; publish(const M&) would
  // always serialise. A message is never changed after publish().
  const sensor_msgs::Imu::Ptr out_ptr = boost::make_shared<sensor_msgs::Imu>(in);
  sensor_msgs::Imu& out = *out_ptr;
  Vec3<double> w = gyr;
  Vec3<double> a(in.linear_acceleration.x, in.linear_acceleration.y, in.linear_acceleration.z);
  if (world_ == World::kNed) {
    // FRD body: y and z flip; the frame is renamed per REP 145.
    w = Vec3<double>(w.x, -w.y, -w.z);
    a = Vec3<double>(a.x, -a.y, -a.z);
    out.header.frame_id += "_ned";
  }
  // The AHRS alone, and what imu/data carries: the aided attitude while offered.
  const Quat<double> q_ahrs_enu = trueEnu(filter_->quaternion());
  const Eigen::Matrix3d P_ahrs = ahrsCovariance();
  Quat<double> q_enu = q_ahrs_enu;
  Eigen::Matrix3d P_enu = P_ahrs;
  if (aided_attitude_) {
    const AidedAttitude::Output a = aided_.output(
        in.header.stamp.toSec(), Eigen::Quaterniond(q_ahrs_enu.w, q_ahrs_enu.x, q_ahrs_enu.y, q_ahrs_enu.z), P_ahrs);
    if (a.switched_to_ahrs) {
      ROS_WARN("ahrs: imu/data: the AHRS alone: no imu/data_nav for %.2f s (navigation without GPS, or stopped), "
               "blended out over %.1f s", aided_.params().timeout_s, aided_.params().blend_s);
    }
    q_enu = Quat<double>(a.orientation.w(), a.orientation.x(), a.orientation.y(), a.orientation.z());
    P_enu = a.covariance;
    last_correction_rad_ = a.correction_rad;
    aided_blending_ = a.blending;
  }
  const Quat<double> q = toWorld(q_enu);
  out.orientation.w = q.w;
  out.orientation.x = q.x;
  out.orientation.y = q.y;
  out.orientation.z = q.z;
  const Eigen::Matrix3d P = covarianceToWorld(P_enu);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.orientation_covariance[3 * r + c] = P(r, c);
  out.angular_velocity.x = w.x;
  out.angular_velocity.y = w.y;
  out.angular_velocity.z = w.z;
  out.linear_acceleration.x = a.x;
  out.linear_acceleration.y = a.y;
  out.linear_acceleration.z = a.z;
  imu_pub_.publish(out_ptr);
  ++count_.published;

  // imu/data_ahrs: the AHRS alone, whatever imu/data carries (for comparison, and for a
  // consumer that must not see the navigation filter's attitude, e.g. the navigation
  // filter itself); built only while someone subscribes.
  if (ahrs_pub_.getNumSubscribers() > 0) {
    const sensor_msgs::Imu::Ptr ahrs_ptr = boost::make_shared<sensor_msgs::Imu>(out);
    const Quat<double> qa = toWorld(q_ahrs_enu);
    ahrs_ptr->orientation.w = qa.w;
    ahrs_ptr->orientation.x = qa.x;
    ahrs_ptr->orientation.y = qa.y;
    ahrs_ptr->orientation.z = qa.z;
    const Eigen::Matrix3d Pa = covarianceToWorld(P_ahrs);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) ahrs_ptr->orientation_covariance[3 * r + c] = Pa(r, c);
    ahrs_pub_.publish(ahrs_ptr);
  }

  // imu/rpy is for people watching (rqt_plot, the ground station): with nobody
  // subscribed, the message, its frame-name copy and the Euler conversion (two atan2, an
  // asin) are skipped.
  if (rpy_pub_.getNumSubscribers() > 0) {
    const geometry_msgs::Vector3Stamped::Ptr rpy_ptr = boost::make_shared<geometry_msgs::Vector3Stamped>();
    geometry_msgs::Vector3Stamped& rpy = *rpy_ptr;
    rpy.header = out.header;
    const Euler<double> e = orientation::eulerFromQuat(q);
    rpy.vector.x = e.roll_rad;
    rpy.vector.y = e.pitch_rad;
    rpy.vector.z = e.yaw_rad;
    rpy_pub_.publish(rpy_ptr);
  }

  if (!publish_tf_) return;
  const tf2_msgs::TFMessage::Ptr tf_msg = boost::make_shared<tf2_msgs::TFMessage>();
  tf_msg->transforms.resize(1);
  geometry_msgs::TransformStamped& t = tf_msg->transforms[0];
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
  tf_pub_.publish(tf_msg);
}

void AhrsRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  boost::recursive_mutex::scoped_lock lock(mutex_);
  const ros::WallTime now = ros::WallTime::now();
  std::string warn;
  auto add = [&](const std::string& w) { warn += (warn.empty() ? "" : "; ") + w; };
  if (last_imu_wall_.isZero() || (now - last_imu_wall_).toSec() > kWarnHoldS) add("no imu/data_raw");
  else if (!started_ || !aligned_) add("aligning");
  if (!last_clip_wall_.isZero() && (now - last_clip_wall_).toSec() < kWarnHoldS)
    add("accelerometer clipped: tilt carried by the gyro");
  if (!last_mag_reject_wall_.isZero() && (now - last_mag_reject_wall_).toSec() < kWarnHoldS) {
    char b[120];
    std::snprintf(b, sizeof b, "magnetometer disturbed (%.2f x the field): heading carried by the gyro",
                  last_mag_ratio_);
    add(b);
  }
  // A magnetometer that was there and fell silent: the filter runs 6D (its heading
  // sigma grows), which the user should see rather than infer.
  const double mag_silent_s = last_mag_wall_.isZero() ? 0.0 : (now - last_mag_wall_).toSec();
  if (mag_silent_s > kWarnHoldS) {
    char b[100];
    std::snprintf(b, sizeof b, "no imu/mag for %.1f s: 6D, heading carried by the gyro", mag_silent_s);
    add(b);
  }
  if (!last_mag_no_tf_wall_.isZero() && (now - last_mag_no_tf_wall_).toSec() < kWarnHoldS)
    add("no tf from the magnetometer's frame to the IMU's: magnetometer readings dropped");
  // Which attitude imu/data carries; the AHRS alone is normal without GPS, so it is no warning.
  const bool aided = aided_attitude_ && aided_.source() == AidedAttitude::Source::kAided;
  const char* source = !aided_attitude_ ? "ahrs (aided_attitude off)" : aided ? "gps_aided" : "ahrs";
  if (warn.empty()) stat.summaryf(diagnostic_msgs::DiagnosticStatus::OK, "running, imu/data: %s",
                                  aided ? "GPS-aided attitude" : "AHRS alone");
  else stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, warn);
  stat.add("filter", filter_->name());
  stat.add("attitude_source", source);
  if (aided_attitude_) {
    stat.add("attitude_blending", aided_blending_);
    stat.addf("aided_correction_deg", "%.3f", last_correction_rad_ * 180.0 / M_PI);
    const double last_offer = aided_.lastOfferTime();
    stat.addf("aided_offer_age_s", "%.3f", last_offer >= 0 && started_ ? last_stamp_.toSec() - last_offer : -1.0);
    stat.add("switches_to_aided", aided_.switchesToAided());
    stat.add("switches_to_ahrs", aided_.switchesToAhrs());
    stat.add("aided_offers_accepted", count_aided_.accepted);
    stat.add("aided_offers_invalid", count_aided_.invalid);
    stat.add("aided_offers_stale", count_aided_.stale);
    stat.add("aided_offers_out_of_order", count_aided_.out_of_order);
  }
  stat.add("aligned", aligned_);
  stat.add("heading_from_mag", heading_from_mag_);
  stat.add("imu_samples", count_.imu);
  stat.add("published", count_.published);
  stat.add("imu_non_finite", count_.imu_non_finite);
  stat.add("accel_invalid", count_.accel_invalid);
  stat.add("accel_clipped", count_.accel_clipped);
  stat.add("skipped_out_of_order", count_.out_of_order);
  stat.add("skipped_duplicate", count_.duplicate);
  stat.add("resets_time_jump", count_.resets_time_jump);
  stat.add("resets_gap", count_.resets_gap);
  stat.add("mag_accepted", count_.mag_accepted);
  stat.add("mag_rejected", count_.mag_disturbed);
  stat.add("mag_invalid", count_.mag_invalid);
  stat.add("mag_stale", count_.mag_stale);
  stat.add("mag_no_transform", count_.mag_no_transform);
  stat.add("mag_tf_lookups", count_.mag_tf_lookups);
  stat.add("aligned_with_mag", count_.align_mag);
  stat.add("aligned_tilt_only", count_.align_tilt_only);
  stat.addf("mag_reference_norm", "%g", mag_expected_norm_ > 0 ? mag_expected_norm_ : mag_monitor_.referenceNorm());
  stat.addf("mag_norm_ratio", "%.3f", last_mag_ratio_);
  stat.addf("tilt_std_deg", "%.3f", started_ ? filter_->tiltStd() * 180.0 / M_PI : 180.0);
  stat.addf("heading_std_deg", "%.3f", started_ ? filter_->headingStd() * 180.0 / M_PI : 180.0);
}

}  // namespace imu_fusion
