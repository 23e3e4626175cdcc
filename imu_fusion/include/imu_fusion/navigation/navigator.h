// INS/GPS/baro/magnetometer navigation: the error-state filter plus everything around it
// that is still ROS-free: sensor-to-body mounting, lever arms, initialisation, datum,
// input checks (finite, time order, staleness), chi-square gating with counters, the
// continuous odom frame, and the naive double-integration baseline.
#pragma once

#include "imu_fusion/gravity.h"
#include "imu_fusion/navigation/control.h"
#include "imu_fusion/navigation/error_state_filter.h"
#include "imu_fusion/navigation/local_datum.h"
#include "imu_fusion/navigation/naive_integrator.h"
#include "imu_fusion/navigation/nav_types.h"
#include "imu_fusion/navigation/odom_frame.h"

#include <deque>
#include <limits>

namespace imu_fusion {
namespace navigation {

struct NavigatorConfig {
  ProcessNoise process_noise;

  // Gravity: this magnitude, or WGS 84 normal gravity at the datum.
  double gravity_mps2 = kStandardGravityMps2;
  bool gravity_from_latitude = false;

  // Mounting. body_from_imu rotates imu_link vectors into base_link.
  Quat body_from_imu = Quat::Identity();
  /// Accelerometer position relative to the gyroscope / rotation centre, imu frame (m):
  /// the board's 5, 3, 0 mm (thesis, table 2). Its rigid-body term is removed.
  Vec3 accel_lever_arm_m = Vec3(0.005, 0.003, 0.0);
  double angular_accel_time_constant_s = 0.02;  ///< low-pass of the differentiated gyro
  /// An accelerometer axis at or beyond this (m/s^2) is clipped: the sample is dropped.
  /// The ADXL345 at +-16 g clips at 157; 0 turns the check off. The AHRS's default too.
  double accel_clip_mps2 = 150.0;
  /// GPS antenna position in the body frame (m).
  Vec3 gps_antenna_lever_arm_m = Vec3::Zero();

  // Datum of the map frame: fixed, or the first good fix.
  bool datum_fixed = false;
  double datum_latitude_deg = 0.0, datum_longitude_deg = 0.0, datum_altitude_m = 0.0;

  // Initialisation.
  double init_window_s = 1.0;               ///< rest window for attitude and gyro bias
  double init_rest_max_gyro_std_rps = 0.02; ///< still enough to take the mean gyro as bias
  double init_rest_max_accel_std_mps2 = 0.2;
  double init_tilt_stddev_rad = 0.03;
  double init_yaw_stddev_rad = 0.15;        ///< with magnetometer or AHRS yaw
  double init_velocity_stddev_mps = 0.5;    ///< when no GPS velocity is at hand
  double init_gyro_bias_stddev_rps = 0.035; ///< when not estimated at rest
  double init_accel_bias_stddev_mps2 = 0.3;

  // Gating: probability of the chi-square gate (per measurement's dimension).
  double gate_probability = 0.9995;
  int gps_reacquire_after_rejections = 10;  ///< consecutive rejected fixes -> re-seed

  // GPS.
  /// Time from the GPS epoch (the instant the fix and velocity describe) to the stamp
  /// the fix arrives with (s). The bridge stamps the arrival of the epoch's first NMEA
  /// sentence, so this is the receiver's computation + output delay: 0.05 s for the
  /// virtual board's Venus638FLPx model, typically 0.1-0.3 s for other receivers. The
  /// fix and velocity are compared with the state of that earlier instant (kept in a
  /// short history of the IMU-propagated state), as PX4 EKF2's fusion time horizon does.
  double gps_delay_s = 0.05;
  /// Whether gps/vel's vertical component is a measurement. NMEA (RMC/VTG) has no
  /// vertical speed and the bridge publishes 0 there: fusing it would pull the climb
  /// rate to zero and gate whole velocity updates in climbs.
  bool gps_velocity_vertical = false;
  double gps_default_stddev_m = 5.0;        ///< when the fix has no covariance
  double gps_horizontal_stddev_floor_m = 0.5;
  double gps_vertical_stddev_floor_m = 1.0;
  bool use_gps_velocity = true;
  double gps_velocity_stddev_mps = 0.15;    ///< TwistStamped has no covariance
  double gps_velocity_stddev_floor_mps = 0.05;

  // Course over ground as heading aid.
  bool use_gps_heading = true;
  double gps_heading_min_speed_mps = 5.0;
  double crab_angle_tolerance_rad = 0.1;    ///< 1-sigma of yaw vs course (wind, sideslip)

  // Barometric altitude.
  bool use_baro = true;
  double baro_default_stddev_m = 0.5;
  double baro_stddev_floor_m = 0.2;
  /// Consecutive baro samples outside the gate after which the baro offset is re-seeded
  /// from the current height (<= 0: never). A barometer that the filter disagrees with for
  /// a second at 25 Hz is not an outlier: the offset (weather, a reference step of the
  /// baro node, heating) has moved faster than the model allows, and gating it out for
  /// good would leave the height to the GPS alone.
  int baro_reacquire_after_rejections = 25;
  /// Seconds of GPS fixes after the baro offset is started (s; <= 0: never) after which
  /// the height level counts as set, as baro_altitude's GPS reference: from then on a
  /// change of the GPS's slow vertical error goes into the GPS error state and the height
  /// follows the barometer, its offset moving only as its random walk allows. Without
  /// it the level keeps averaging the GPS, and a GPS error that moves after take-off (by
  /// metres over minutes) moves the height above the take-off point with it.
  double baro_level_time_s = 5.0;

  /// Height of the take-off point (where the filter initialises, at rest) above the
  /// WGS 84 ellipsoid (m); NaN: unknown, the first fix gives the level. When known, the
  /// first fix's vertical error goes into the GPS error state instead of the position,
  /// and the barometer holds that level (the node converts a take-off altitude above MSL
  /// with the geoid separation).
  double takeoff_altitude_m = std::numeric_limits<double>::quiet_NaN();
  double takeoff_altitude_stddev_m = 0.5;

  // Magnetometer heading.
  bool use_mag = true;
  double declination_rad = 0.0;             ///< magnetic declination, east positive
  double mag_default_stddev_t = 5.0e-7;
  double mag_heading_stddev_floor_rad = 0.03;
  double mag_field_tolerance = 0.25;        ///< |B| deviation (fraction) counted as disturbed
  double mag_update_period_s = 0.1;

  // AHRS orientation (imu/data).
  bool use_orientation = true;
  double orientation_default_stddev_rad = 0.05;
  double orientation_stddev_floor_rad = 0.01;
  double orientation_update_period_s = 0.1;
  double orientation_yaw_offset_rad = 0.0;  ///< added to the AHRS yaw (e.g. declination)

  // Time.
  /// Rate at which the error covariance is propagated (Hz; <= 0 or above the IMU rate:
  /// at every IMU sample). The nominal state is integrated at every sample; the
  /// transitions of the samples in between are multiplied together and applied at once,
  /// and always before any measurement update, reseed or published output, so updates
  /// see the covariance of their own instant. 100 Hz: a quarter of the 400 Hz
  /// propagations, same accuracy (README, navigation section).
  double covariance_rate_hz = 100.0;
  double max_imu_dt_s = 0.1;                ///< larger gaps are bridged, not integrated
  double time_jump_back_s = 1.0;  ///< an IMU stamp this far back resets; less: skipped (the AHRS's policy)
  double max_measurement_age_s = 0.5;       ///< |t_meas - t_filter| allowed for aids
};

/// The parameters a user tunes in flight (the node's dynamic_reconfigure,
/// cfg/Navigation.cfg): noise densities, measurement defaults and floors, the gate, the
/// re-acquisition counts and the aids' switches. None needs a re-initialisation.
/// f(name, ref) with ref a double&, int& or bool&.
template <class Config, class F>
void visitTunables(Config& c, F&& f) {
  auto& n = c.process_noise;
  f("accel_noise_density_mps2_rthz", n.accel_noise_density_mps2_rthz);
  f("gyro_noise_density_rps_rthz", n.gyro_noise_density_rps_rthz);
  f("accel_bias_random_walk_mps3_rthz", n.accel_bias_random_walk_mps3_rthz);
  f("gyro_bias_random_walk_rps2_rthz", n.gyro_bias_random_walk_rps2_rthz);
  f("baro_bias_random_walk_m_rthz", n.baro_bias_random_walk_m_rthz);
  f("gps_bias_stddev_h_m", n.gps_bias_stddev_h_m);
  f("gps_bias_stddev_v_m", n.gps_bias_stddev_v_m);
  f("gps_default_stddev_m", c.gps_default_stddev_m);
  f("gps_horizontal_stddev_floor_m", c.gps_horizontal_stddev_floor_m);
  f("gps_vertical_stddev_floor_m", c.gps_vertical_stddev_floor_m);
  f("gps_velocity_stddev_mps", c.gps_velocity_stddev_mps);
  f("gps_velocity_stddev_floor_mps", c.gps_velocity_stddev_floor_mps);
  f("crab_angle_tolerance_rad", c.crab_angle_tolerance_rad);
  f("baro_default_stddev_m", c.baro_default_stddev_m);
  f("baro_stddev_floor_m", c.baro_stddev_floor_m);
  f("mag_heading_stddev_floor_rad", c.mag_heading_stddev_floor_rad);
  f("orientation_stddev_floor_rad", c.orientation_stddev_floor_rad);
  f("gate_probability", c.gate_probability);
  f("gps_reacquire_after_rejections", c.gps_reacquire_after_rejections);
  f("baro_reacquire_after_rejections", c.baro_reacquire_after_rejections);
  f("use_gps_velocity", c.use_gps_velocity);
  f("use_gps_heading", c.use_gps_heading);
  f("use_baro", c.use_baro);
  f("use_mag", c.use_mag);
}

/// Everything a node publishes, in one place.
struct NavOutput {
  double t_s = 0.0;
  NominalState state;                  ///< map frame
  ErrorCovariance covariance = ErrorCovariance::Identity();
  Vec3 angular_rate_body_rps = Vec3::Zero();
  Vec3 odom_position_m = Vec3::Zero();
  Quat odom_orientation = Quat::Identity();
  Quat map_from_odom_rotation = Quat::Identity();
  Vec3 map_from_odom_translation = Vec3::Zero();
  Vec3 naive_position_m = Vec3::Zero();
  Vec3 naive_velocity_mps = Vec3::Zero();
  Quat naive_orientation = Quat::Identity();
  /// Bias- and lever-arm-corrected specific force of the last IMU sample (body frame),
  /// the gravity removed from it and that sample's interval, for the acceleration.
  Vec3 specific_force_body_mps2 = Vec3::Zero();
  double gravity_mps2 = 9.80665;
  double imu_dt_s = 0.0;
  /// Position covariance (3x3, map) and attitude covariance about the map axes (3x3).
  Mat3 positionCovariance() const { return covariance.block<3, 3>(0, 0); }
  Mat3 velocityCovariance() const { return covariance.block<3, 3>(3, 3); }
  Mat3 attitudeCovarianceWorld() const;
  /// Gravity-free acceleration of the body origin in the body frame (m/s^2):
  /// a = (f - b_a) + R' g, the corrected specific force plus gravity seen in the body.
  Vec3 linearAccelerationBody() const;
  /// Its covariance (m^2/s^4) to first order in the error state: an attitude error
  /// dtheta tilts the gravity removed by [R' g]x dtheta, an accelerometer bias error
  /// adds -db_a, and the sample's own white noise adds `noise_variance_mps2_2` per axis.
  Mat3 linearAccelerationCovariance(double noise_variance_mps2_2) const;
};

class Navigator {
 public:
  explicit Navigator(const NavigatorConfig& config = NavigatorConfig());

  const NavigatorConfig& config() const { return cfg_; }
  /// Changes that need no re-initialisation (noise, gates, switches) take effect at once.
  void setConfig(const NavigatorConfig& config);
  /// Back to "waiting for attitude"; the datum is kept only when fixed by configuration.
  void reset();

  // Control from outside (navigator_control.cpp). A refused request leaves the filter
  // untouched and says why.
  /// Position and attitude (and their covariance) in the map frame; the velocity becomes
  /// zero unless kept; the biases stay. Only while running (before, the first fix sets
  /// the pose). odom restarts at the new pose, as at initialisation.
  ControlResult setPose(const PoseRequest& r);
  /// Moves the map frame's origin; a running state is re-expressed around it (position,
  /// and velocity, attitude and the GPS error turned by the angle between the two ENU
  /// frames). Kept across reset(), like a configured datum.
  ControlResult setDatum(double latitude_deg, double longitude_deg, double altitude_m);

  InputResult addImu(const ImuSample& s);
  InputResult addGpsFix(const GpsFix& f);
  InputResult addGpsVelocity(const GpsVelocity& v);
  InputResult addBaro(const BaroAltitude& b);
  InputResult addMag(const MagSample& m);

  NavPhase phase() const { return phase_; }
  bool running() const { return phase_ == NavPhase::kRunning; }
  /// Everything a node publishes. With `sync_covariance` (the default) the covariance is
  /// first brought up to the filter time (propagating the pending IMU steps); without,
  /// `covariance` is the last propagated one, at most 1 / covariance_rate_hz old (for
  /// callers that only want the state at every sample and should not force propagation).
  NavOutput output(bool sync_covariance = true) const;
  const ErrorStateFilter& filter() const { return filter_; }
  const LocalDatum& datum() const { return datum_; }
  const InputCounters& counters() const { return counters_; }
  std::uint64_t resetCount() const { return resets_; }
  /// Entries of the delayed-measurement history: bounded by time (historyLength()) and,
  /// whatever the stamps do (held just above each other by a stepped clock, a 4 kHz
  /// board), by count.
  std::size_t historySize() const { return history_.size(); }
  static constexpr std::size_t kMaxHistory = 8192;  ///< 2 s at 4 kHz
  double lastImuTime() const { return last_imu_t_s_; }
  double lastGpsTime() const { return last_gps_accepted_t_s_; }  ///< < 0: none yet
  double lastGpsMahalanobis2() const { return last_gps_d2_; }
  double gateThreshold(int dof) const { return dof == 1 ? gate1_ : dof == 2 ? gate2_ : gate3_; }
  double gravity() const { return filter_.gravity(); }
  /// Whether the filter's level came from the configured take-off altitude.
  bool takeoffLevelUsed() const { return takeoff_level_used_; }
  /// Whether the height level is set (take-off altitude, or baro_level_time_s of fixes).
  bool levelSet() const { return takeoff_level_used_ || level_set_; }
  /// Variance of the absolute level (m^2) that the filter's covariance no longer carries
  /// once the level is set from the GPS; output() adds it to the height's variance.
  double levelVarianceM2() const { return level_set_ ? level_variance_m2_ : 0.0; }

 private:
  InputResult record(Sensor s, InputResult r) {
    counters_.add(s, r);
    return r;
  }
  bool measurementTimeOk(double t_s) const;
  void accumulateInitWindow(const Vec3& f_body, const Vec3& w_body, double t_s);
  void tryInitialise(const GpsFix* fix);
  InputResult updateYaw(double measured_yaw_rad, double variance_rad2, Sensor sensor, const Quat* q_then = nullptr);
  template <int M>
  UpdateOutcome runUpdate(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, kErrorStates>& H,
                          const Eigen::Matrix<double, M, M>& R, double gate);
  Vec3 removeLeverArm(const Vec3& f_body, const Vec3& w_body, double dt_s);
  Mat3 gpsCovariance(const GpsFix& f) const;
  void seedBaroOffset(double baro_altitude_m, double var_m2, double t_s);

  /// The IMU-propagated state at an earlier instant, for delayed measurements. The
  /// history is corrected together with the state (each update shifts it by the same
  /// correction), so it is the current best estimate of the past trajectory.
  struct PastState {
    double t_s = 0.0;
    Vec3 position_m = Vec3::Zero();
    Vec3 velocity_mps = Vec3::Zero();
    Quat orientation = Quat::Identity();
    Vec3 angular_rate_body_rps = Vec3::Zero();
  };
  /// The state at t_s (interpolated; the oldest kept if older; the current one if newer
  /// or without history). `lag_s` = filter time - the returned state's time.
  PastState stateAt(double t_s, double* lag_s) const;
  void recordHistory();
  double historyLength() const;
  NavigatorConfig cfg_;
  double gate1_ = 0.0, gate2_ = 0.0, gate3_ = 0.0;
  ErrorStateFilter filter_;
  LocalDatum datum_;
  OdomFrame odom_;
  NaiveIntegrator naive_;
  InputCounters counters_;
  NavPhase phase_ = NavPhase::kWaitingForAttitude;
  std::uint64_t resets_ = 0;

  // Time.
  bool have_imu_t_ = false;
  double last_imu_t_s_ = 0.0;
  double last_imu_dt_s_ = 0.0;  ///< interval of the last integrated sample
  // Lever arm: previous bias-corrected rate and filtered angular acceleration.
  bool have_prev_rate_ = false;
  Vec3 prev_rate_body_rps_ = Vec3::Zero();
  Vec3 angular_accel_body_rps2_ = Vec3::Zero();

  // Initialisation window.
  double window_start_t_s_ = 0.0;
  int window_n_ = 0;
  Vec3 window_f_sum_ = Vec3::Zero(), window_f_sq_ = Vec3::Zero();
  Vec3 window_w_sum_ = Vec3::Zero(), window_w_sq_ = Vec3::Zero();
  bool attitude_ready_ = false;
  Quat init_orientation_ = Quat::Identity();
  bool init_yaw_known_ = false;
  bool init_bias_known_ = false;
  Vec3 init_gyro_bias_rps_ = Vec3::Zero();
  double init_gyro_bias_var_ = 0.0;
  bool at_rest_ = false;

  // Latest aids for the initialisation.
  bool have_mag_ = false;
  double last_mag_t_s_ = 0.0;
  Vec3 last_mag_body_t_ = Vec3::Zero();
  double mag_reference_t_ = 0.0;
  double last_mag_update_t_s_ = -1e300;
  bool have_gps_vel_ = false;
  double last_gps_vel_t_s_ = 0.0;
  Vec3 last_gps_vel_mps_ = Vec3::Zero();

  double last_orientation_update_t_s_ = -1e300;
  double last_gps_accepted_t_s_ = -1.0;
  double last_gps_d2_ = 0.0;
  int gps_consecutive_rejections_ = 0;

  // Baro: whether its offset state has been started, and the current run of gated samples.
  bool baro_offset_known_ = false;
  int baro_consecutive_rejections_ = 0;
  bool takeoff_level_used_ = false;
  bool level_set_ = false;
  double level_start_t_s_ = 0.0;   ///< when the baro offset was (re)started
  double level_variance_m2_ = 0.0;

  std::deque<PastState> history_;  ///< oldest first, one per IMU prediction
};

}  // namespace navigation
}  // namespace imu_fusion
