<?xml version="1.0"?>
<package format="2">
  <name>imu_stack</name>
  <version>0.1.0</version>
  <description>The whole inertial stack in one process: the board driver, the GPS bridge, the altitude blend, the AHRS and the navigation filter on the driver's reader thread (launch single_process:=true).</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>imu_board_driver</depend>
  <depend>gps_nmea_bridge</depend>
  <depend>baro_altitude</depend>
  <depend>imu_fusion</depend>
  <build_depend>eigen</build_depend>
</package>
