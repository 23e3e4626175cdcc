cmake_minimum_required(VERSION 3.16)
project(gps_nmea_bridge)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs geometry_msgs diagnostic_updater imu_stack_msgs nodelet pluginlib)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES gps_nmea_parser gps_nmea_bridge_ros
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs diagnostic_updater imu_stack_msgs)

set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")
include_directories(include ${catkin_INCLUDE_DIRS})

include(cmake/targets.cmake)
include(cmake/nodelets.cmake)   # the node as a nodelet
