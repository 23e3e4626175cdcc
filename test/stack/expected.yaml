# What every way of running the stack must publish on the virtual board (the stack_*.test
# files load it into /stack_test): topics at their rates and frames, the tf chain, the
# services and the diagnostics names of every component.
topics:
  - {topic: /imu/data_raw, rate_hz: 400, frame_id: imu_link}
  - {topic: /imu/mag, rate_hz: 75, frame_id: imu_link}
  - {topic: /pressure, rate_hz: 30, frame_id: imu_link}
  - {topic: /temperature, rate_hz: 0.9}
  - {topic: /gps/nmea_sentence, rate_hz: 5}
  - {topic: /gps/fix, rate_hz: 0.8, max_rate_hz: 1.5, frame_id: gps}
  - {topic: /gps/vel, rate_hz: 0.8}
  - {topic: /gps/vel_cov, rate_hz: 0.8, frame_id: gps}
  - {topic: /imu/data, rate_hz: 400, frame_id: imu_link}
  - {topic: /imu/data_ahrs, rate_hz: 400, frame_id: imu_link}
  - {topic: /imu/data_nav, rate_hz: 40, frame_id: imu_link}
  - {topic: /altitude, rate_hz: 20}
  - {topic: /altitude/baro, rate_hz: 20}
  - {topic: /odometry/filtered, rate_hz: 40}
  - {topic: /odometry/naive, rate_hz: 40}
  - {topic: /accel/filtered, rate_hz: 40, frame_id: base_link}
  - {topic: /gps/filtered, rate_hz: 10}
  - {topic: /diagnostics, rate_hz: 1}
tf_chain: [[map, odom], [odom, base_link], [base_link, imu_link], [map, imu_link]]
services: [/imu_board_driver/set_streaming, /imu_board_driver/gather, /imu_board_driver/send_frame,
           /ahrs/set_parameters, /navigation/reset]
diagnostics: ["imu_board_driver: ", "ahrs: ", "navigation: ", "baro_altitude: ", "gps_nmea_bridge: "]
# Values some status must show in its last report: [name prefix, key, value]. With GPS,
# imu/data carries the navigation filter's attitude (imu_fusion/README.md, "GPS-aided
# attitude").
diagnostic_values: [["ahrs: ", attitude_source, gps_aided]]
