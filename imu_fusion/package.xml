<?xml version="1.0"?>
<package format="2">
  <name>imu_fusion</name>
  <version>0.1.0</version>
  <description>Portable orientation (Mahony, Madgwick, complementary, Kalman), calibration and INS/GPS/baro navigation core, with the AHRS and navigation nodes.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>imu_stack_msgs</depend>  <!-- Altitude, GeoidSeparation (in); Gather (scripts/calibrate) -->
  <depend>nodelet</depend>    <!-- the node also as a nodelet (nodelet_plugins.xml) -->
  <depend>pluginlib</depend>
  <depend>tf2_msgs</depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosbag</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
