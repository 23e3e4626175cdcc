// ROS wiring of the altitude core (see baro_altitude_ros.h and README.md).
#include "baro_altitude/baro_altitude_ros.h"

#include "baro_altitude/reference_request.h"
#include "baro_altitude/vertical_acceleration.h"

#include <boost/make_shared.hpp>

#include <cmath>
#include <cstdio>

namespace baro_altitude {

namespace {

template <typename T>
void param(const ros::NodeHandle& pnh, const std::string& name, T& value) {
  pnh.param(name, value, value);
}

}  // namespace

bool loadParams(const ros::NodeHandle& pnh, NodeParams& p, std::string& error) {
  AltitudeEstimatorConfig<double>& c = p.core;
  std::string mode = "kalman", reference = "known_altitude", gps_reference = "ellipsoid";
  param(pnh, "mode", mode);
  if (mode == "kalman") c.mode = BlendMode::kKalman;
  else if (mode == "hdop_weighted") c.mode = BlendMode::kHdopWeighted;
  else { error = "~mode must be kalman or hdop_weighted, not '" + mode + "'"; return false; }

  param(pnh, "reference_mode", reference);
  if (reference == "known_altitude") c.reference.mode = ReferenceMode::kKnownAltitude;
  else if (reference == "qnh") c.reference.mode = ReferenceMode::kQnh;
  else if (reference == "gps") c.reference.mode = ReferenceMode::kGps;
  else { error = "~reference_mode must be known_altitude, qnh or gps, not '" + reference + "'"; return false; }
  param(pnh, "reference_altitude_m", c.reference.reference_altitude_m);
  param(pnh, "qnh_pa", c.reference.qnh_pa);
  param(pnh, "baro_reference_time_s", c.reference.averaging_time_s);
  param(pnh, "gps_reference_time_s", c.reference.gps_reference_time_s);
  param(pnh, "gps_reference_max_stddev_m", c.reference.gps_reference_max_stddev_m);
  param(pnh, "gps_reference_timeout_s", c.gps_reference_timeout_s);
  param(pnh, "provisional_reference_stddev_m", c.provisional_reference_stddev_m);
  param(pnh, "use_measured_temperature", c.reference.use_measured_temperature);
  if (checkPressure(c.reference.qnh_pa) != InputError::kNone) { error = "~qnh_pa out of range"; return false; }
  if (checkAltitude(c.reference.reference_altitude_m) != InputError::kNone) {
    error = "~reference_altitude_m out of range";
    return false;
  }

  param(pnh, "temperature_coeff_pa_per_k", c.temperature_coeff_pa_per_k);
  param(pnh, "temperature_ref_c", c.temperature_ref_c);

  param(pnh, "gps_altitude_reference", gps_reference);
  if (gps_reference == "ellipsoid") p.gps_altitude_is_ellipsoidal = true;
  else if (gps_reference == "msl") p.gps_altitude_is_ellipsoidal = false;
  else { error = "~gps_altitude_reference must be ellipsoid or msl, not '" + gps_reference + "'"; return false; }
  param(pnh, "geoid_separation_m", p.geoid_separation_m);
  if (std::isfinite(p.geoid_separation_m) && std::fabs(p.geoid_separation_m) > 200.0) {
    error = "~geoid_separation_m must be within +-200 m (the geoid is within +-110 m of the ellipsoid)";
    return false;
  }
  param(pnh, "gps_default_stddev_m", c.gps_default_stddev_m);
  param(pnh, "gps_min_stddev_m", c.gps_min_stddev_m);
  param(pnh, "gps_uere_m", p.gps_uere_m);
  param(pnh, "use_imu", c.use_imu);
  param(pnh, "gravity_mps2", p.gravity_mps2);
  param(pnh, "frame_id", p.frame_id);

  KalmanAltitudeConfig<double>& k = c.kalman;
  param(pnh, "baro_stddev_m", k.baro_stddev_m);
  param(pnh, "accel_noise_density", k.accel_noise_density);
  param(pnh, "imu_accel_noise_density", k.imu_accel_noise_density);
  param(pnh, "bias_noise_density", k.bias_noise_density);
  param(pnh, "bias_rate_noise_density", k.bias_rate_noise_density);
  param(pnh, "initial_bias_stddev_m", k.initial_bias_stddev_m);
  param(pnh, "initial_bias_rate_stddev_mps", k.initial_bias_rate_stddev_mps);
  param(pnh, "gps_gate_chi2", k.gps_gate_chi2);
  param(pnh, "gps_error_tau_s", k.gps_error_tau_s);
  param(pnh, "gps_error_correlated_fraction", k.gps_error_correlated_fraction);
  param(pnh, "gps_reacquire_after_s", c.gps_reacquire_after_s);

  HdopBlendConfig<double>& h = c.hdop;
  param(pnh, "hdop_threshold", h.hdop_threshold);
  param(pnh, "hdop_previous_weight", h.previous_weight);
  param(pnh, "hdop_baro_weight", h.baro_weight);
  param(pnh, "hdop_gps_weight", h.gps_weight);

  param(pnh, "baro_timeout_s", c.baro_timeout_s);
  param(pnh, "gps_timeout_s", c.gps_timeout_s);
  param(pnh, "imu_timeout_s", c.imu_timeout_s);
  if (pnh.getParam("time_jump_reset_s", c.time_jump_back_s))
    ROS_WARN("baro_altitude: ~time_jump_reset_s is now ~time_jump_back_s (the stack's one time-jump policy): "
             "using %.3f s", c.time_jump_back_s);
  param(pnh, "time_jump_back_s", c.time_jump_back_s);
  param(pnh, "max_measurement_lag_s", c.max_measurement_lag_s);

  const double positives[] = {k.baro_stddev_m, k.accel_noise_density, k.imu_accel_noise_density,
                              k.gps_gate_chi2, c.gps_default_stddev_m, c.gps_min_stddev_m, p.gps_uere_m,
                              c.reference.averaging_time_s, c.baro_timeout_s, c.gps_timeout_s,
                              c.imu_timeout_s, h.hdop_threshold, h.baro_weight, c.time_jump_back_s,
                              c.max_measurement_lag_s};
  for (double v : positives)
    if (!(v > 0.0) || !std::isfinite(v)) {
      error = "noise, gate, timeout, weight and time parameters must be positive and finite";
      return false;
    }
  const double non_negatives[] = {k.bias_noise_density, k.bias_rate_noise_density, k.initial_bias_stddev_m,
                                  k.initial_bias_rate_stddev_mps, h.previous_weight, h.gps_weight,
                                  c.reference.gps_reference_time_s, c.gps_reacquire_after_s};
  for (double v : non_negatives)
    if (!(v >= 0.0) || !std::isfinite(v)) {
      error = "noise densities, initial sigmas, weights and reference times must be >= 0";
      return false;
    }
  if (!(k.gps_error_tau_s >= 0.0) || !std::isfinite(k.gps_error_tau_s) ||
      !(k.gps_error_correlated_fraction >= 0.0 && k.gps_error_correlated_fraction <= 1.0)) {
    error = "gps_error_tau_s must be >= 0 and gps_error_correlated_fraction within 0..1";
    return false;
  }
  return true;
}

BaroAltitudeRos::BaroAltitudeRos(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeParams& params)
    : params_(params), estimator_(params.core), updater_(nh, pnh, pnh.getNamespace()) {

  altitude_pub_ = nh.advertise<Altitude>("altitude", 20);
  baro_pub_ = nh.advertise<Altitude>("altitude/baro", 20);
  pressure_sub_ = nh.subscribe("pressure", 50, &BaroAltitudeRos::onPressure, this, ros::TransportHints().tcpNoDelay());
  temperature_sub_ = nh.subscribe("temperature", 50, &BaroAltitudeRos::onTemperature, this);
  fix_sub_ = nh.subscribe("gps/fix", 10, &BaroAltitudeRos::onFix, this);
  if (params_.gps_altitude_is_ellipsoidal && !std::isfinite(params_.geoid_separation_m))
    geoid_sub_ = nh.subscribe("gps/geoid_separation", 10, &BaroAltitudeRos::onGeoidSeparation, this);
  if (params_.core.use_imu)
    imu_sub_ = nh.subscribe("imu/data", 200, &BaroAltitudeRos::onImu, this, ros::TransportHints().tcpNoDelay());
  set_reference_srv_ = pnh.advertiseService("set_reference", &BaroAltitudeRos::onSetReference, this);
  updater_.setHardwareID("baro_altitude");
  updater_.add("altitude", this, &BaroAltitudeRos::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_.update(); });
  char geoid[96];
  if (!params_.gps_altitude_is_ellipsoidal)
    std::snprintf(geoid, sizeof geoid, "MSL");
  else if (std::isfinite(params_.geoid_separation_m))
    std::snprintf(geoid, sizeof geoid, "ellipsoidal, geoid separation %.2f m (~geoid_separation_m)",
                  params_.geoid_separation_m);
  else
    std::snprintf(geoid, sizeof geoid, "ellipsoidal, geoid separation from gps/geoid_separation");
  ROS_INFO("baro_altitude: mode %s, reference %s, GPS altitude %s, IMU %s",
           params_.core.mode == BlendMode::kKalman ? "kalman" : "hdop_weighted",
           params_.core.reference.mode == ReferenceMode::kKnownAltitude ? "known altitude"
           : params_.core.reference.mode == ReferenceMode::kQnh         ? "QNH"
                                                                         : "GPS average",
           geoid, params_.core.use_imu ? "on" : "off");
}

bool BaroAltitudeRos::handle(InputError e, const char* what) {
  if (e == InputError::kNone) return true;
  if (e == InputError::kTimeJumpedBack) {
    ROS_WARN("baro_altitude: %s stamp jumped back in time (bag loop or clock restart): resetting", what);
    restartEstimator();
    ++resets_;
    return false;
  }
  last_error_ = std::string(what) + ": " + describe(e);
  ROS_WARN_THROTTLE(5.0, "baro_altitude: %s rejected: %s", what, describe(e));
  return false;
}

void BaroAltitudeRos::onPressure(const sensor_msgs::FluidPressure::ConstPtr& msg) {
  const InputError e = estimator_.addPressure(toMicroseconds(msg->header.stamp), msg->fluid_pressure);
  if (e == InputError::kTimeJumpedBack) {
    handle(e, "pressure");
    handle(estimator_.addPressure(toMicroseconds(msg->header.stamp), msg->fluid_pressure), "pressure");
  } else if (!handle(e, "pressure")) {
    ++rejected_pressure_;
  }
  publishIfNew(msg->header);
}

void BaroAltitudeRos::onTemperature(const sensor_msgs::Temperature::ConstPtr& msg) {
  const InputError e = estimator_.addTemperature(toMicroseconds(msg->header.stamp), msg->temperature);
  if (e == InputError::kTimeJumpedBack) {
    handle(e, "temperature");
    estimator_.addTemperature(toMicroseconds(msg->header.stamp), msg->temperature);
  } else if (!handle(e, "temperature")) {
    ++rejected_temperature_;
  }
}

void BaroAltitudeRos::onFix(const sensor_msgs::NavSatFix::ConstPtr& msg) {
  if (msg->status.status < sensor_msgs::NavSatStatus::STATUS_FIX || std::isnan(msg->altitude)) {
    ++fixes_without_fix_;  // no fix, or a 2D fix (altitude NaN): nothing to use, not an error
    return;
  }
  double separation_m = 0.0;
  if (!geoidSeparation(separation_m)) {
    // An ellipsoidal height is never taken for MSL: without a separation the fix waits.
    ++fixes_without_geoid_;
    ROS_WARN_THROTTLE(10.0, "baro_altitude: no geoid separation yet (no gps/geoid_separation from "
                      "gps_nmea_bridge, ~geoid_separation_m unset): GPS fix not used (%u so far)",
                      fixes_without_geoid_);
    return;
  }
  const double altitude_msl = msg->altitude - separation_m;
  double variance = -1.0, hdop = -1.0;  // unknown
  if (msg->position_covariance_type != sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN) {
    variance = msg->position_covariance[8];
    // The GPS node puts HDOP^2 UERE^2 / 2 on each horizontal axis.
    const double horizontal = msg->position_covariance[0] + msg->position_covariance[4];
    if (horizontal > 0.0) hdop = std::sqrt(horizontal) / params_.gps_uere_m;
    if (!(variance > 0.0)) variance = -1.0;  // a zero vertical variance is not believable
  }
  const int64_t t = toMicroseconds(msg->header.stamp);
  InputError e = estimator_.addGps(t, altitude_msl, variance, hdop);
  if (e == InputError::kTimeJumpedBack) {
    handle(e, "GPS fix");
    e = estimator_.addGps(t, altitude_msl, variance, hdop);
  } else if (!handle(e, "GPS fix")) {
    ++rejected_gps_;
  }
  if (e == InputError::kNone) {  // usable for a GPS re-reference
    last_gps_used_time_ = ros::Time::now();
    last_gps_variance_m2_ = variance;
  }
  publishIfNew(msg->header);
}

void BaroAltitudeRos::onGeoidSeparation(const imu_stack_msgs::GeoidSeparation::ConstPtr& msg) {
  if (!std::isfinite(msg->geoid_separation_m) || std::fabs(msg->geoid_separation_m) > 200.0) {
    handle(InputError::kNotFinite, "gps/geoid_separation");  // the geoid is within +-110 m
    return;
  }
  if (!have_geoid_msg_ || msg->source != geoid_msg_.source) {
    if (msg->source == imu_stack_msgs::GeoidSeparation::SOURCE_NONE)
      ROS_WARN("baro_altitude: the GPS knows no geoid separation (receiver sends none, no geoid model): "
               "its altitude is taken as MSL, as gps_nmea_bridge publishes it then");
    else
      ROS_INFO("baro_altitude: geoid separation %.2f m from the %s (gps/geoid_separation)",
               msg->geoid_separation_m,
               msg->source == imu_stack_msgs::GeoidSeparation::SOURCE_RECEIVER ? "receiver" : "geoid model");
  }
  geoid_msg_ = *msg;
  have_geoid_msg_ = true;
}

void BaroAltitudeRos::restartEstimator() {
  estimator_.reset();
  published_seq_ = published_baro_seq_ = 0;
  announced_source_ = false;
}

bool BaroAltitudeRos::onSetReference(imu_stack_msgs::SetReference::Request& req,
                                     imu_stack_msgs::SetReference::Response& res) {
  ReferenceMode requested = ReferenceMode::kKnownAltitude;
  const char* why = nullptr;
  if (!parseReferenceMode(req.mode.c_str(), requested)) {
    why = "mode must be known_altitude, qnh or gps";
  } else {
    // The GPS mode needs a fix that reached the core lately, and a good enough one.
    const bool gps_usable = !last_gps_used_time_.isZero() &&
                            (ros::Time::now() - last_gps_used_time_).toSec() <= params_.core.gps_timeout_s;
    const double max_sd = params_.core.reference.gps_reference_max_stddev_m;
    const double var = last_gps_variance_m2_ < 0.0 ? params_.core.gps_default_stddev_m * params_.core.gps_default_stddev_m
                                                   : last_gps_variance_m2_;
    why = checkReferenceRequest(requested, req.value, gps_usable, var <= max_sd * max_sd);
  }
  res.success = why == nullptr;
  if (!res.success) {
    res.message = std::string("refused: ") + why;
    ++references_refused_;
    last_reference_answer_ = res.message;
    ROS_WARN("baro_altitude: set_reference %s %g %s", req.mode.c_str(), req.value, res.message.c_str());
    return true;
  }
  // A new reference for the next averaging: the estimator starts again, as at power-on.
  params_.core.reference = withReference(params_.core.reference, requested, req.value);
  estimator_.setConfig(params_.core);
  restartEstimator();
  char msg[200];
  const double avg_s = params_.core.reference.averaging_time_s;
  if (requested == ReferenceMode::kKnownAltitude)
    std::snprintf(msg, sizeof msg, "averaging the pressure for %.1f s; it is %.2f m MSL", avg_s, req.value);
  else if (requested == ReferenceMode::kQnh)
    std::snprintf(msg, sizeof msg, "averaging the pressure for %.1f s; altitude against QNH %.0f Pa", avg_s, req.value);
  else
    std::snprintf(msg, sizeof msg, "averaging the pressure for %.1f s, then the GPS for %.1f s", avg_s,
                  params_.core.reference.gps_reference_time_s);
  res.message = msg;
  ++references_set_;
  last_reference_answer_ = res.message;
  ROS_INFO("baro_altitude: set_reference %s: %s", req.mode.c_str(), msg);
  return true;
}

bool BaroAltitudeRos::geoidSeparation(double& separation_m) const {
  if (!params_.gps_altitude_is_ellipsoidal) {
    separation_m = 0.0;
    return true;
  }
  if (std::isfinite(params_.geoid_separation_m)) {
    separation_m = params_.geoid_separation_m;
    return true;
  }
  if (!have_geoid_msg_) return false;
  separation_m = geoid_msg_.geoid_separation_m;  // 0 with SOURCE_NONE: the fix is MSL then
  return true;
}

const char* BaroAltitudeRos::geoidSourceName() const {
  if (!params_.gps_altitude_is_ellipsoidal) return "none needed (~gps_altitude_reference msl)";
  if (std::isfinite(params_.geoid_separation_m)) return "parameter ~geoid_separation_m";
  if (!have_geoid_msg_) return "unknown (no gps/geoid_separation yet): GPS not used";
  switch (geoid_msg_.source) {
    case imu_stack_msgs::GeoidSeparation::SOURCE_RECEIVER: return "receiver (gps/geoid_separation)";
    case imu_stack_msgs::GeoidSeparation::SOURCE_MODEL: return "geoid model (gps/geoid_separation)";
    default: return "none known: GPS altitude is the receiver's MSL (gps/geoid_separation)";
  }
}

void BaroAltitudeRos::onImu(const sensor_msgs::Imu::ConstPtr& msg) {
  if (msg->orientation_covariance[0] == -1.0) {
    ROS_WARN_THROTTLE(10.0, "baro_altitude: imu/data has no orientation; vertical acceleration unavailable");
    return;
  }
  const auto& q = msg->orientation;
  const auto& f = msg->linear_acceleration;  // specific force in the body frame
  double accel_up = 0.0;
  if (!verticalAccelerationEnu(q.w, q.x, q.y, q.z, f.x, f.y, f.z, params_.gravity_mps2, accel_up)) {
    handle(InputError::kNotFinite, "imu/data orientation or acceleration");
    ++rejected_imu_;
    return;
  }
  const int64_t t = toMicroseconds(msg->header.stamp);
  const InputError e = estimator_.addVerticalAcceleration(t, accel_up);
  if (e == InputError::kTimeJumpedBack) {
    handle(e, "imu/data");
  } else if (!handle(e, "imu/data")) {
    ++rejected_imu_;
  }
}

void BaroAltitudeRos::fill(const AltitudeSolution<double>& s, const std_msgs::Header& trigger, Altitude& out) const {
  out.header.stamp.fromNSec(static_cast<uint64_t>(s.stamp_us) * 1000u);
  out.header.frame_id = params_.frame_id.empty() ? trigger.frame_id : params_.frame_id;
  out.altitude_msl_m = s.altitude_msl_m;
  out.altitude_msl_variance_m2 = s.altitude_msl_variance_m2;
  out.altitude_relative_m = s.altitude_relative_m;
  out.vertical_speed_mps = s.vertical_speed_mps;
  out.vertical_speed_variance_m2ps2 = s.vertical_speed_variance_m2ps2;
  out.baro_bias_m = s.baro_bias_m;
  out.baro_bias_variance_m2 = s.baro_bias_variance_m2;
  out.gps_rejected_count = s.gps_rejected_count;
  switch (s.source) {
    case Source::kBlend: out.source = Altitude::SOURCE_BLEND; break;
    case Source::kGpsOnly: out.source = Altitude::SOURCE_GPS_ONLY; break;
    default: out.source = Altitude::SOURCE_BARO_ONLY; break;
  }
}

void BaroAltitudeRos::publishIfNew(const std_msgs::Header& trigger) {
  if (estimator_.baroOutputSequence() != published_baro_seq_) {
    published_baro_seq_ = estimator_.baroOutputSequence();
    const auto b = estimator_.baroSolution();
    if (b.valid) {
      // Shared pointers: no serialisation for a subscriber in the same nodelet manager.
      const Altitude::Ptr msg = boost::make_shared<Altitude>();
      fill(b, trigger, *msg);
      baro_pub_.publish(msg);
    }
  }
  if (estimator_.outputSequence() == published_seq_) return;
  published_seq_ = estimator_.outputSequence();
  const auto s = estimator_.solution();
  if (!s.valid) return;
  if (!announced_source_ || s.source != last_source_) {
    ROS_INFO("baro_altitude: altitude source is now: %s", describe(s.source));
    last_source_ = s.source;
    announced_source_ = true;
  }
  const Altitude::Ptr msg = boost::make_shared<Altitude>();
  fill(s, trigger, *msg);
  altitude_pub_.publish(msg);
  last_output_time_ = ros::Time::now();
}

void BaroAltitudeRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const auto s = estimator_.solution();
  const bool stale = last_output_time_.isZero() || (ros::Time::now() - last_output_time_).toSec() > 2.0;
  double separation_m = 0.0;
  const bool geoid_known = geoidSeparation(separation_m);
  if (!s.valid || stale) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 estimator_.reference().pressureReady() || estimator_.outputSequence() > 0
                     ? "no altitude output (no barometer and no GPS)"
                     : "waiting for barometer or GPS (reference calibration)");
  } else if (!geoid_known) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "no geoid separation: GPS altitude not used (gps/geoid_separation, ~geoid_separation_m)");
  } else if (s.source == Source::kBlend) {
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "barometer + GPS blend");
  } else {
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, describe(s.source));
  }
  stat.add("source", describe(s.source));
  stat.add("mode", params_.core.mode == BlendMode::kKalman ? "kalman" : "hdop_weighted");
  stat.add("altitude_msl_m", s.altitude_msl_m);
  stat.add("altitude_stddev_m", std::sqrt(std::max(0.0, s.altitude_msl_variance_m2)));
  stat.add("altitude_relative_m", s.altitude_relative_m);
  stat.add("vertical_speed_mps", s.vertical_speed_mps);
  stat.add("baro_bias_m", s.baro_bias_m);
  stat.add("reference_pressure_pa", estimator_.reference().referencePressurePa());
  stat.add("reference_altitude_m", estimator_.reference().referenceAltitudeM());
  stat.add("reference_ready", estimator_.reference().altitudeReady());
  stat.add("reference_fallback", estimator_.referenceFallback());
  stat.add("gps_fixes_gated", s.gps_rejected_count);
  stat.add("rejected_pressure", rejected_pressure_);
  stat.add("rejected_temperature", rejected_temperature_);
  stat.add("rejected_gps", rejected_gps_);
  stat.add("rejected_imu", rejected_imu_);
  stat.add("gps_messages_without_altitude", fixes_without_fix_);
  stat.add("geoid_separation_source", geoidSourceName());
  stat.add("geoid_separation_m", geoid_known ? std::to_string(separation_m) : std::string("unknown"));
  stat.add("gps_fixes_without_geoid_separation", fixes_without_geoid_);
  stat.add("resets_on_time_jump", resets_);
  stat.add("references_set", references_set_);
  stat.add("references_refused", references_refused_);
  stat.add("last_set_reference", last_reference_answer_.empty() ? std::string("none") : last_reference_answer_);
  stat.add("last_error", last_error_.empty() ? std::string("none") : last_error_);
}

}  // namespace baro_altitude
