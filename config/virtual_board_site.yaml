# The virtual board's site and its barometer calibration: what a user of a real board
# would put in altitude.yaml after surveying the field and running
# `scripts/calibrate baro` (imu_fusion/README.md, "Calibration"), and the local
# magnetic declination for the orientation and navigation nodes. Loaded over
# altitude.yaml, fusion.yaml and navigation.yaml by launch/virtual_board.launch only.
baro_altitude:
  reference_mode: known_altitude   # the start point's altitude is known (thesis 6.2)
  reference_altitude_m: 220.0      # m MSL: the virtual board's field (its ~start_alt_m)
  geoid_separation_m: 40.0         # m: the virtual board's ~geoid_separation_m
  # The barometer's temperature coefficient is applied by the driver, from
  # config/virtual_board_calibration.yaml (baro:), so none here.
  temperature_coeff_pa_per_k: 0.0
ahrs:
  declination: 0.10472             # rad: the virtual board's field, 6 deg east (its earth model)
navigation:
  declination_rad: 0.10472         # rad, same field
