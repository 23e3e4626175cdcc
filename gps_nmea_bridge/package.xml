<?xml version="1.0"?>
<package format="2">
  <name>gps_nmea_bridge</name>
  <version>0.1.0</version>
  <description>Defensive NMEA 0183 parser and node: sentences from the board or a serial GPS to NavSatFix, velocity and time reference.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>imu_stack_msgs</depend>  <!-- NmeaSentence (in), GeoidSeparation (out) -->
  <depend>geographiclib</depend>
  <depend>nodelet</depend>    <!-- the node also as a nodelet (nodelet_plugins.xml) -->
  <depend>pluginlib</depend>
  <exec_depend>rospy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>imu_board_driver</test_depend>  <!-- virtual_board_gps.test -->
  <test_depend>rosbag</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
