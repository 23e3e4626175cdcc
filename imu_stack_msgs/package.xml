<?xml version="1.0"?>
<package format="2">
  <name>imu_stack_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services of the RC-aircraft inertial stack: raw board samples, NMEA sentences, the fused altitude, the geoid separation, the driver's send_frame and gather services.</description>
  <maintainer email="imu-stack@example.org">RC IMU stack developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
