<?xml version="1.0"?>
<package format="2">
  <name>imu_stack_tests</name>
  <version>0.1.0</version>
  <description>Whole-stack integration tests of the RC-aircraft IMU stack (rostest on the virtual board).</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <test_depend>imu_board_driver</test_depend>
  <test_depend>imu_fusion</test_depend>
  <test_depend>imu_stack</test_depend>
  <test_depend>imu_stack_msgs</test_depend>
  <test_depend>gps_nmea_bridge</test_depend>
  <test_depend>baro_altitude</test_depend>
  <test_depend>imu_board_firmware</test_depend>
</package>
