cmake_minimum_required(VERSION 3.16)
project(imu_board_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_updater tf2 tf2_ros nodelet pluginlib imu_stack_msgs)
find_package(Boost REQUIRED COMPONENTS system)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES imu_board_codec imu_board_core imu_board_driver_ros
  CATKIN_DEPENDS roscpp std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_updater imu_stack_msgs)

# Real recordings for data tests (../shared/data beside the repository); tests skip
# with a message when the folder is absent. IMU_STACK_DATA_DIR in the environment wins.
set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")

include_directories(include ${catkin_INCLUDE_DIRS})

# Each part of the package keeps its targets in a file of its own.
include(cmake/codec.cmake)                   # ROS-free frame decoder/encoder, frame_dump
include(cmake/core.cmake)                    # ROS-free calibration, stamping, serial port
include(cmake/virtual_board.cmake)           # simulated flight and the virtual board
include(cmake/driver_node.cmake)             # the driver node and its rostests
include(cmake/nodelets.cmake)                # the driver and static_frames as nodelets
