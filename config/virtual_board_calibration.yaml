# The virtual board's calibration (unit 1, the default `unit`; valid for every `seed`,
# which only draws the noise), in the driver's schema (calibration.yaml documents every
# key): what the calibration tools would write for this board after the thesis's
# procedures (imu_fusion/README.md, "Calibration"). Loaded by launch/virtual_board.launch
# instead of calibration.yaml. Regenerate (or make another unit's):
#   virtual_board_capture --print-truth-calibration --unit=N
# The gyro offset is the power-on bias; the filters track its slow walk. test_sim_sensors
# checks that unit 1's truth still equals the lines below.
calibration:
  accel: {scale_mps2_per_count: 0.038245935, offset_counts: [1.49686477268, 2.38785747365, -0.435485821178], gain: [1.00085275855, 0.998157868232, 0.997013992679], axes: [x, y, z]}
  gyro: {scale_radps_per_count: 0.00121414208834, offset_counts: [6.43745379497, 10.5355628474, 13.0821629705], gain: [0.99994053483, 1.01006057169, 0.993835234351], axes: [x, y, z]}
  mag: {scale_tesla_per_count: 9.17431192661e-08, offset_counts: [129.483722924, 58.2855892898, 45.5031300647], gain: [1, 1, 1], soft_iron: [1.00719937756, 0.0232250622513, -0.00360154620834, 0.0232250622513, 0.960682682646, -0.0327825361177, -0.00360154620834, -0.0327825361177, 1.01991755206], axes: [x, y, z]}
  baro: {temperature_coefficient_pa_per_degc: 3, reference_temperature_degc: 20}
