cmake_minimum_required(VERSION 3.16)
project(gps_nmea_bridge)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs sensor_msgs geometry_msgs diagnostic_updater imu_board_driver nodelet pluginlib
  message_generation)

# GeoidSeparation.msg: the geoid separation beside gps/fix (README, topics).
add_message_files(DIRECTORY msg FILES GeoidSeparation.msg)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES gps_nmea_parser gps_nmea_bridge_ros
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs diagnostic_updater imu_board_driver
    message_runtime)

set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")
include_directories(include ${catkin_INCLUDE_DIRS})

include(cmake/targets.cmake OPTIONAL)
include(cmake/nodelets.cmake OPTIONAL)   # the node as a nodelet
