<?xml version="1.0"?>
<package format="2">
  <name>baro_altitude</name>
  <version>0.1.0</version>
  <description>Barometric altitude and its blend with GPS altitude (portable core), with a node publishing altitude, vertical speed and variances.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>nodelet</depend>    <!-- the node also as a nodelet (nodelet_plugins.xml) -->
  <depend>pluginlib</depend>
  <depend>imu_stack_msgs</depend>  <!-- Altitude (out), GeoidSeparation (in) -->
  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
