<?xml version="1.0"?>
<package format="2">
  <name>imu_board_driver</name>
  <version>0.1.0</version>
  <description>Serial driver for the RC-aircraft inertial board: decodes its ASCII frames, applies calibration, publishes REP 145 IMU topics; includes a virtual board on a pseudo-terminal.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>nav_msgs</depend>   <!-- virtual_board: truth as nav_msgs/Odometry -->
  <depend>rosbag</depend>     <!-- virtual_board: replay of a bag -->
  <depend>rosgraph_msgs</depend>  <!-- virtual_board: ~publish_clock -->
  <depend>nodelet</depend>    <!-- the node also as a nodelet (nodelet_plugins.xml) -->
  <depend>pluginlib</depend>
  <depend>imu_stack_msgs</depend>  <!-- RawSample, NmeaSentence, SendFrame, Gather -->
  <test_depend>rostest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
