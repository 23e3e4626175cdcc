cmake_minimum_required(VERSION 3.16)
project(imu_board_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_updater tf2 tf2_ros nodelet pluginlib message_generation)
find_package(Boost REQUIRED COMPONENTS system)

add_message_files(FILES NmeaSentence.msg RawSample.msg)
add_service_files(FILES SendFrame.srv Gather.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES imu_board_codec imu_board_core imu_board_driver_ros
  CATKIN_DEPENDS roscpp std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_updater message_runtime)

# Real recordings for data tests (../shared/data beside the repository); tests skip
# with a message when the folder is absent. IMU_STACK_DATA_DIR in the environment wins.
set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")

include_directories(include ${catkin_INCLUDE_DIRS})

# Each part of the package keeps its targets in a file of its own.
include(cmake/codec.cmake OPTIONAL)          # ROS-free frame decoder/encoder, frame_dump
include(cmake/core.cmake OPTIONAL)           # ROS-free calibration, stamping, serial port
include(cmake/virtual_board.cmake OPTIONAL)  # simulated flight and the virtual board
include(cmake/driver_node.cmake OPTIONAL)    # the driver node and its rostests
include(cmake/nodelets.cmake OPTIONAL)       # the driver and static_frames as nodelets
