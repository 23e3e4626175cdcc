# navigation_node: INS/GPS/baro/magnetometer error-state Kalman filter. Loaded into the
# node's private namespace (<rosparam command="load" file=".../config/navigation.yaml"/>).
# Every key is optional; the value here is the default unless marked. Units in the names.
# Full description: imu_fusion/README.md, "Navigation". The noise densities, measurement
# defaults and floors, gate and re-acquisition counts and the use_* aid switches are also
# set at run time by dynamic_reconfigure (imu_fusion/cfg/Navigation.cfg, same defaults).

mode: eskf                         # eskf | naive (the thesis's double integration as the main output)
imu_topic: imu/data_raw            # or imu/data_ahrs (the AHRS alone: its orientation aids the attitude);
                                   # imu/data carries this filter's own attitude while GPS-aided, so with
                                   # imu/data here the attitude is not offered (no feedback loop)
map_frame: map
odom_frame: odom
base_frame: base_link
publish_tf: true
publish_map_odom: true             # false: only odom -> base_link (odometry then in odom)
publish_rate_hz: 50.0              # odometry/tf/gps/filtered rate; 0 = every IMU sample
imu_tf_timeout_s: 2.0              # wait for tf base_link -> imu_link, then identity + warning

# datum: [lat_deg, lon_deg, alt_m]  # map origin (altitude above the ellipsoid); unset: first good fix;
                                   # moved at run time by the ~set_datum service
gravity_mps2: 9.80665
gravity_from_latitude: false       # true: WGS 84 normal gravity at the datum instead
accel_lever_arm_m: [0.005, 0.003, 0.0]   # accelerometer relative to the gyro, imu_link (thesis table 2)
angular_accel_time_constant_s: 0.02
gps_antenna_lever_arm_m: [0.0, 0.0, 0.0] # antenna in base_link

# Process noise (continuous-time densities)
accel_noise_density_mps2_rthz: 0.004
gyro_noise_density_rps_rthz: 0.001
accel_bias_random_walk_mps3_rthz: 0.0002
gyro_bias_random_walk_rps2_rthz: 0.00002
baro_bias_random_walk_m_rthz: 0.05
gps_bias_stddev_h_m: 0.7           # slowly varying part of the GPS error (Gauss-Markov state)
gps_bias_stddev_v_m: 3.0           # m; a consumer receiver's vertical error: several metres, mostly slow
gps_bias_time_constant_s: 60.0

# Initialisation
init_window_s: 1.0
init_rest_max_gyro_std_rps: 0.02
init_rest_max_accel_std_mps2: 0.2
init_tilt_stddev_rad: 0.03
init_yaw_stddev_rad: 0.15
init_velocity_stddev_mps: 0.5
init_gyro_bias_stddev_rps: 0.035
init_accel_bias_stddev_mps2: 0.3

# Gating and GPS
gate_probability: 0.9995
accel_clip_mps2: 150.0              # m/s^2; an accelerometer axis at or beyond it is clipped: sample dropped (0 = off). Default 150
gps_reacquire_after_rejections: 10
gps_delay_s: 0.05                  # s from the GPS epoch to the fix's stamp (the bridge stamps the first
                                   # NMEA sentence's arrival): fix and velocity are compared with the state
                                   # of their epoch. 0.05 = the virtual board's receiver; 0.1-0.3 typical
                                   # for others (PX4 EKF2_GPS_DELAY: 0.11). Range 0..1
gps_velocity_vertical: false       # fuse gps/vel's z too; false for NMEA (no vertical speed, the bridge sends 0)
gps_default_stddev_m: 5.0
gps_horizontal_stddev_floor_m: 0.5
gps_vertical_stddev_floor_m: 1.0
use_gps_velocity: true
gps_velocity_stddev_mps: 0.15
gps_velocity_stddev_floor_mps: 0.05
use_gps_heading: true
gps_heading_min_speed_mps: 5.0
crab_angle_tolerance_rad: 0.1

# Barometer (imu_stack_msgs/Altitude)
use_baro: true
baro_topic: altitude/baro          # the barometer alone (altitude = baro_altitude's blend would count the GPS twice)
baro_default_stddev_m: 0.5
baro_stddev_floor_m: 0.2
baro_reacquire_after_rejections: 25  # samples gated in a row -> baro offset re-seeded (0: never). Default 25
baro_level_time_s: 5.0             # s of fixes after the baro offset starts, then the height level counts as set:
                                   # the GPS's slow error no longer moves the height (0: never). Default 5
# Known take-off altitude (m above MSL, converted with gps/geoid_separation or
# geoid_separation_m): the absolute level from the barometer instead of the first fix.
# takeoff_altitude_m: 220.0        # Default unset
takeoff_altitude_stddev_m: 0.5     # m, its 1-sigma. Default 0.5
# geoid_separation_m: 40.0         # m, overrides gps/geoid_separation. Default unset

# Magnetometer heading (imu/mag, tesla)
use_mag: true
declination_rad: 0.0
mag_default_stddev_t: 5.0e-7
mag_heading_stddev_floor_rad: 0.03
mag_field_tolerance: 0.25
mag_update_period_s: 0.1

# GPS-aided attitude offered to imu/data (imu_fusion/README.md, "GPS-aided attitude"): the
# attitude of the IMU frame on imu/data_nav at publish_rate_hz, while GPS-aided
publish_aided_attitude: true       # default true; false: never offered (imu/data = the AHRS alone)
aided_attitude_max_gps_age_s: 15.0  # s, default 15: offered while the last accepted GPS fix is at most this old (a short outage keeps the inertial attitude)
aided_attitude_max_stddev_rad: 0.1   # rad, default 0.1 (5.7 deg): ...and every axis' attitude sigma at most this

# AHRS orientation (imu_topic's orientation, when it has one)
use_orientation: true
orientation_default_stddev_rad: 0.05
orientation_stddev_floor_rad: 0.01
orientation_update_period_s: 0.1
orientation_yaw_offset_rad: 0.0

# Time
covariance_rate_hz: 100.0          # covariance propagation rate (the nominal state runs at every IMU
                                   # sample; updates and outputs always bring it up to date first);
                                   # <= 0: every sample
max_imu_dt_s: 0.1
time_jump_back_s: 1.0              # s, an IMU stamp this far back resets the filter; less: skipped (formerly time_jump_back_tolerance_s). Default 1.0
max_measurement_age_s: 0.5
