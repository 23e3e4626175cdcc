calibration:
  gyro: {gain: [1e300, 1, 1], offset_counts: [-1e308, 0, 0]}
