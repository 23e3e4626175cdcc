# imu_fusion/ahrs_node: orientation filter of the RC aircraft. Loaded into the node's
# private namespace (<rosparam command="load" file="$(find ...)/config/fusion.yaml"/>).
# Every key is optional; omitted keys keep the core's defaults, which are also the
# values shown here unless a comment says otherwise. All filter keys can be changed
# while running: rosrun dynamic_reconfigure dynparam set /ahrs kp 0.2
# Full list with units: imu_fusion/README.md, "AHRS node".

filter: decoupled            # decoupled (default) | mahony | madgwick | complementary | kalman
fixed_frame: odom            # tf parent (REP 105)
base_frame: base_link        # tf child via the static base_link -> imu_link transform ("" = sensor frame)
publish_tf: true
world_frame: enu             # enu | ned | nwu (ned renames frames *_ned, body FRD)
declination: 0.0             # rad, east positive: magnetic -> true north
yaw_offset: 0.0              # rad, added to the yaw after the declination
use_mag: true                # false: 6D (no imu/mag subscription)
use_gps_speed: true          # gps/vel gives the forward speed for the turn compensation; false: airspeed_mps only. Default true

# imu/data's source (imu_fusion/README.md, "GPS-aided attitude"): the navigation filter's
# attitude while it offers it on imu/data_nav (GPS-aided), else the AHRS alone;
# imu/data_ahrs always carries the AHRS alone.
aided_attitude: true         # default true; false: imu/data is the AHRS alone (the behaviour before), imu/data_nav ignored
aided_timeout_s: 0.5         # s, default 0.5: no imu/data_nav for this long -> the AHRS alone (> the navigation's output period, 1/publish_rate_hz)
aided_blend_s: 2.0           # s, default 2.0: each switch is blended over this long (no jump in yaw or tilt); 0 = at once

# Input robustness (imu_fusion/README.md, "Time, clipping, magnets"); values = defaults.
# Time-step policy of every filter (input_gate.h; the same time_jump_back_s as the
# navigation filter and baro_altitude).
time_jump_back_s: 1.0        # s, default 1.0: stamps this far back reset (bag loop); less: sample skipped
max_dt_s: 0.5                # s, default 0.5: a longer forward gap re-aligns instead of being integrated (formerly max_gap_s)
accel_clip_mps2: 150.0       # m/s^2, default 150 (96 % of the ADXL345's +-16 g): an axis at it = clipped, gyro only; 0 off
mag_reject_ratio: 2.0        # unitless, default 2: |m| beyond 2x / under 1/2 of the field always rejected; <= 1 off
mag_expected_norm: 0.0       # imu/mag unit (T), default 0 = learn the field from the first readings
align_mag_wait_s: 0.25       # s, default 0.25: after a (re)start, wait this long for imu/mag before a tilt-only start

# The accelerometer model of the decoupled and mahony filters (madgwick, complementary
# and kalman have none and ignore the parameters down to turn_rate_tau_s).
# The board (thesis table 2): accelerometer 5, 3, 0 mm from the gyroscope.
lever_arm_x_m: 0.005
lever_arm_y_m: 0.003
lever_arm_z_m: 0.0

# Coordinated turns. With gps/vel (or airspeed_mps > 0) the centripetal acceleration
# omega x v is removed. Without a speed the accelerometer is trusted less once the
# turn rate about the vertical, low-passed over turn_rate_tau_s, exceeds the threshold.
# The core's default threshold is 0 (off: hand-held motion such as BROAD has sustained
# yaw rates that are not turns); on the aircraft it is on.
airspeed_mps: 0.0            # configured forward speed when gps/vel is missing, 0 = unknown
speed_timeout_s: 2.0
forward_accel_compensation: true  # also remove the forward acceleration dv/dt of the gps/vel speed (take-off run, climb). Default true
turn_rate_threshold_rad_s: 0.1  # rad/s, on for the aircraft. Default 0 (off)
turn_rate_tau_s: 2.0

# decoupled (the default filter)
tau_acc_s: 3.0               # accelerometer low-pass in the almost-inertial frame, s
tau_mag_s: 15.0              # heading correction, s
bias_tau_s: 300.0            # gyro bias from persistent tilt corrections, s
rest_bias_tau_s: 3.0         # gyro bias at rest, s
bias_limit_rad_s: 0.035
tau_acc_damping: 0.70710678  # damping ratio of that low-pass (0.707 = Butterworth)
tilt_hold_rate_rad_s: 0.01   # tilt hold: not tilting while the perpendicular rate stays below this ...
tilt_hold_cross_axis: 0.05   # ... plus this fraction of the rate about the vertical (0 rate = off)

# Mahony (thesis 3.12-3.18 + 3.3)
kp: 0.1
ki: 0.005
fast_rotation_threshold_rad_s: 3.0
fast_rotation_factor: 1.5
