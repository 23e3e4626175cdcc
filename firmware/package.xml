<?xml version="1.0"?>
<package format="2">
  <name>imu_board_firmware</name>
  <version>0.1.0</version>
  <description>The board's firmware (STM32F4 bare metal: ADXL345, ITG-3200, HMC5883L and BMP085 drivers, the frame protocol, the on-board filters of the portable core), its host tests against register models of the chips, and the sensor server that stands in for the I2C bus under QEMU.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>imu_board_driver</build_depend>
  <build_depend>imu_fusion</build_depend>
  <build_depend>baro_altitude</build_depend>
  <exec_depend>imu_board_driver</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>imu_fusion</test_depend>
</package>
