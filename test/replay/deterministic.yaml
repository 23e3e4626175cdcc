# The deterministic configuration of the record/replay test: estimates that depend on one
# input stream only, so that ROS's delivery order between topics (which a replay does not
# reproduce) cannot change them.
ahrs:
  use_mag: false   # 6D: imu/data from imu/data_raw alone (a magnetometer sample may reach
                   # the node before or after the IMU sample of the same frame)
  use_gps_speed: false  # the forward speed from gps/vel arrives asynchronously too
  aided_attitude: false  # imu/data from the AHRS alone: the navigation filter's attitude
                         # (imu/data_nav) arrives asynchronously as well
