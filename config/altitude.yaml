# baro_altitude_node: barometer + GPS altitude. Loaded into the node's private
# namespace (<rosparam command="load" file=".../config/altitude.yaml"/>). Every key
# is optional; the default is given after "Default". Units in the names.
# Full description: baro_altitude/README.md.

# Blend: kalman (altitude, vertical speed, barometer bias and its rate) or
# hdop_weighted (the thesis's weighted average, 5.1). Default kalman
mode: kalman

# Barometer reference (thesis 6.2): known_altitude | qnh | gps. Default known_altitude (set to gps here)
reference_mode: gps                # the field altitude of a real board is rarely known; virtual_board.launch uses known_altitude
reference_altitude_m: 0.0          # m MSL of the start point (known_altitude mode; 220 for the virtual board, config/virtual_board_site.yaml). Default 0
qnh_pa: 101325.0                   # Pa, qnh mode. Default 101325
baro_reference_time_s: 2.0         # s of pressure averaged at start. Default 2
gps_reference_time_s: 10.0         # s of good fixes averaged (gps mode). Default 10
gps_reference_max_stddev_m: 10.0   # m, a "good" fix has a vertical sigma below this. Default 10
gps_reference_timeout_s: 120.0     # s without good fixes -> reference_altitude_m (gps mode). Default 120
provisional_reference_stddev_m: 1000.0  # m, gps mode: sigma of the absolute level until the GPS reference is averaged (added to the MSL variance). Default 1000
use_measured_temperature: false    # ISA reference temperature from the sensor instead of the standard. Default false

# Temperature compensation p_corr = p - coeff * (T - T_ref), coeff = d(p_measured)/dT.
# The driver can apply the same correction (calibration.yaml, baro:): use ONE of the
# two. The virtual board's BMP085 (3 Pa/K from 20 degC, virtual_board
# --print_truth_calibration) is set in config/virtual_board_site.yaml. Default 0 / 25
temperature_coeff_pa_per_k: 0.0    # from `scripts/calibrate baro` on your board (the virtual board's is in config/virtual_board_site.yaml)
temperature_ref_c: 20.0          # degC at which the coefficient gives no correction. Default 25

# GPS: NavSatFix.altitude is ellipsoidal (REP/system.md); MSL = altitude - geoid separation,
# the separation from gps_nmea_bridge's gps/geoid_separation (the receiver's GGA field 11,
# else GeographicLib's geoid model). Until one is known, fixes are not used (diagnostics say so).
gps_altitude_reference: ellipsoid  # ellipsoid | msl. Default ellipsoid
# geoid_separation_m: 40.0         # m, overrides gps/geoid_separation (a GPS driver without it). Default unset
gps_default_stddev_m: 5.0          # m, vertical sigma of a fix without covariance. Default 5
gps_min_stddev_m: 0.3              # m, floor on a reported vertical sigma. Default 0.3
gps_uere_m: 4.0                    # m, HDOP = horizontal sigma / this (hdop_weighted mode). Default 4

# IMU vertical acceleration (imu/data, orientation needed) as the process input. Default false
use_imu: false
gravity_mps2: 9.80665              # m/s^2 subtracted from the up specific force. Default 9.80665

# Kalman model (README "Kalman model").
baro_stddev_m: 0.3                 # m, barometer altitude noise (BMP085 ~3 Pa). Default 0.5
accel_noise_density: 1.0           # m/s^2/sqrt(Hz), manoeuvre noise without IMU. Default 1.0
imu_accel_noise_density: 0.35      # m/s^2/sqrt(Hz), with the IMU input. Default 0.35
bias_noise_density: 0.02           # m/sqrt(s), barometer bias random walk. Default 0.02
bias_rate_noise_density: 0.0003    # m/s/sqrt(s), bias rate random walk (weather trend). Default 0.0003
initial_bias_stddev_m: 10.0        # m, qnh reference only: barometer level uncertainty once the GPS is there (known_altitude / gps: the reference is the level, 0). Default 10
initial_bias_rate_stddev_mps: 0.003  # m/s, bias rate uncertainty once the GPS is there (every mode). Default 0.003
gps_gate_chi2: 9.0                 # innovation gate y^2/S (1 DOF; 9 = 3 sigma). Default 9
# GPS correlated vertical error (first-order Gauss-Markov state g, README "Kalman model"):
# a consumer receiver's vertical error is several metres and mostly slow (atmosphere,
# geometry, multipath), correlated over minutes, so averaging fixes does not shrink it as
# 1/sqrt(N); taken as white, 5 fixes/s pin the bias to the GPS's wander and the height
# above take-off follows it. 0.9 of the fix's reported (VDOP x UERE) variance is taken as
# correlated, with a 5-minute time constant; with reference_mode gps the level starts at
# g's uncertainty, fully correlated with it.
gps_error_tau_s: 300.0             # s, time constant of g (0: no such state). Default 120
gps_error_correlated_fraction: 0.9 # share of the fix's vertical variance that is g's (0..1; 0: fixes white). Default 0
gps_reacquire_after_s: 10.0        # s of continuous gating before the GPS is trusted again. Default 10

# hdop_weighted mode.
hdop_threshold: 2.5                # GPS ignored above this HDOP. Default 2.5
hdop_previous_weight: 4.0          # weight of the previous output. Default 4
hdop_baro_weight: 1.0              # weight of the barometer altitude. Default 1
hdop_gps_weight: 1.0               # GPS weight times 1/HDOP^2. Default 1

# Source timeouts.
baro_timeout_s: 1.0                # s. Default 1
gps_timeout_s: 3.0                 # s (GPS at 1 Hz). Default 3
imu_timeout_s: 0.2                 # s. Default 0.2
time_jump_back_s: 1.0              # s, a stamp this far back resets the estimator (formerly time_jump_reset_s). Default 1
max_measurement_lag_s: 1.0         # s, older than the filter state: used at its own time up to this. Default 1
frame_id: ""                       # header frame of the output; empty: the input's. Default ""
