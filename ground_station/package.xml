<?xml version="1.0"?>
<package format="2">
  <name>ground_station</name>
  <version>0.1.0</version>
  <description>The thesis's PC program as a web page: a node that serves a single-page app over HTTP and streams the stack's state over a WebSocket (Boost.Beast), with commands to the board and rosbag recording.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>     <!-- board/frames (std_msgs/String) -->
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>imu_stack_msgs</depend>
  <depend>gps_nmea_bridge</depend>  <!-- the NMEA parser (gps_nmea_parser) -->
  <depend>boost</depend>
  <exec_depend>rosbag</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>imu_board_driver</test_depend>
  <test_depend>baro_altitude</test_depend>
  <test_depend>imu_fusion</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>python3-websocket</test_depend>
</package>
