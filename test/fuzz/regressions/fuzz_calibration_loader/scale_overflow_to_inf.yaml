calibration:
  accel: {scale_mps2_per_count: 1e308}
