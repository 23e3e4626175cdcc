# The virtual board's site and its barometer calibration: what a user of a real board
# would put in altitude.yaml after surveying the field and running
# `scripts/calibrate baro` (imu_fusion/README.md, "Calibration"). Loaded over
# altitude.yaml by launch/virtual_board.launch only.
baro_altitude:
  reference_mode: known_altitude   # the start point's altitude is known (thesis 6.2)
  reference_altitude_m: 220.0      # m MSL: the virtual board's field (its ~start_alt_m)
  geoid_separation_m: 40.0         # m: the virtual board's ~geoid_separation_m
  temperature_coeff_pa_per_k: 3.0  # Pa/K: the simulated BMP085's warm-up error (~baro_temperature_coeff_pa_per_degc)
  temperature_ref_c: 20.0          # degC: the simulated barometer's reference temperature
