# Calibration of the inertial board's raw counts into SI units in imu_link, read by
# imu_board_driver (file given by its ~calibration_file parameter, or the same keys as
# ROS parameters under ~calibration/). Written by the calibration tools (imu_fusion).
# For each 3-axis sensor:
#   si = axes( soft_iron * (gain .* (raw - offset_counts)) * scale )
# Every key is optional; a missing key keeps the default shown here (datasheet values).
calibration:
  accel:
    # ADXL345 full resolution: 3.9 mg per count * 9.80665 m/s^2 per g. [m/s^2 per count]
    scale_mps2_per_count: 0.038245935
    # Zero-g offset per axis, thesis 3.35. [counts], default [0, 0, 0]
    offset_counts: [0, 0, 0]
    # Gain correction per axis, thesis 3.34/3.36. [unitless], default [1, 1, 1]
    gain: [1, 1, 1]
    # Signed axis permutation into imu_link (FLU): output axis i = the named sensor
    # axis, e.g. [x, -y, -z]. [names], default [x, y, z]
    axes: [x, y, z]
  gyro:
    # ITG-3200: 14.375 counts per deg/s -> (pi/180)/14.375. [rad/s per count]
    scale_radps_per_count: 0.0012141420883438813
    # Zero-rate offset per axis, measured at rest (thesis 3.38). [counts], default [0, 0, 0]
    offset_counts: [0, 0, 0]
    # Gain correction per axis from a known rotation (thesis 3.38). [unitless], default [1, 1, 1]
    gain: [1, 1, 1]
    # Signed axis permutation into imu_link. [names], default [x, y, z]
    axes: [x, y, z]
  mag:
    # HMC5883L gain setting 1: 1090 counts per gauss, 1 gauss = 1e-4 T. [T per count]
    scale_tesla_per_count: 9.174311926605505e-08
    # Hard-iron offset per axis (min/max centre or ellipsoid fit). [counts], default [0, 0, 0]
    offset_counts: [0, 0, 0]
    # Soft-iron correction, 3x3 row-major, must be non-singular. [unitless], default identity
    soft_iron: [1, 0, 0,
                0, 1, 0,
                0, 0, 1]
    # Signed axis permutation into imu_link. [names], default [x, y, z]
    axes: [x, y, z]
  baro:
    # BMP085 pressure temperature drift: p_corr = p - coefficient * (t - reference).
    # [Pa per degC], default 0.0 (no correction)
    temperature_coefficient_pa_per_degc: 0.0
    # Temperature at which the pressure needs no correction. [degC], default 20.0
    reference_temperature_degc: 20.0
