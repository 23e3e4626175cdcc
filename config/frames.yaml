# Fixed mounting of the board on the aircraft, published by imu_board_driver/static_frames.
# xyz in metres, rpy in radians (REP 103: x forward, y left, z up in base_link).
transforms:
  - {parent: base_link, child: imu_link, xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}   # board at the CG, axes aligned
  - {parent: base_link, child: gps, xyz: [0.0, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}       # GPS antenna 5 cm above
