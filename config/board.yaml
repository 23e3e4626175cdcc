# imu_board_driver: the board on its serial line. Loaded into the driver's private
# namespace by launch/board.launch and launch/virtual_board.launch.
port: /dev/ttyUSB0              # serial device (a character device; symlinks fine). Default /dev/ttyUSB0
baud: 115200                    # 8N1 raw. Default 115200
mode: stream                    # stream: send S1 and take every frame | poll: send R1 at poll_rate_hz. Default stream
poll_rate_hz: 100.0             # Hz, poll mode only. Default 100
frame_id: imu_link              # frame of imu/data_raw, imu/mag, pressure, temperature. Default imu_link
gps_frame_id: gps               # frame of gps/nmea_sentence and board/fix. Default gps
board_world_frame_id: board_world  # frame of board/position, board/velocity (the board's world in ENU). Default board_world
board_uere_m: 4.0                  # m, range error sizing board/fix's covariance from the board's HDOP. Default 4
board_geoid_separation_m: 0.0      # m, added to the board's altG until a relayed GGA gives it. Default 0
linear_acceleration_stddev: 0.04   # m/s^2, per axis, into the covariance diagonal. Default 0.04 (ADXL345)
angular_velocity_stddev: 0.007     # rad/s, per axis. Default 0.007 (ITG-3200)
magnetic_field_stddev: 3.0e-7      # T, per axis. Default 3e-7 (HMC5883L, about 3 mG)
pressure_stddev_pa: 3.0            # Pa, FluidPressure.variance = stddev^2. Default 3
temperature_stddev_degc: 0.5       # degC. Default 0.5
reconnect_max_interval_s: 1.0      # s, cap of the reopen back-off (at most 1). Default 1
no_data_timeout_s: 1.0             # s, connected but silent this long -> diagnostics WARN. Default 1
send_checksum: false               # append *HH to commands (firmware built with checksums). Default false
realtime_priority: 0               # reader thread SCHED_FIFO priority 1..99 (needs CAP_SYS_NICE); 0 normal. Default 0
