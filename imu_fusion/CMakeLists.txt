cmake_minimum_required(VERSION 3.16)
project(imu_fusion)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs tf2 tf2_ros tf2_geometry_msgs
  diagnostic_updater dynamic_reconfigure imu_board_driver baro_altitude gps_nmea_bridge nodelet pluginlib tf2_msgs)
find_package(Eigen3 REQUIRED)

# dynamic_reconfigure configs must be generated before catkin_package().
include(cmake/reconfigure.cmake OPTIONAL)

catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS roscpp std_msgs sensor_msgs geometry_msgs nav_msgs tf2 tf2_ros
                 diagnostic_updater dynamic_reconfigure imu_board_driver baro_altitude
  DEPENDS EIGEN3)

set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

include(cmake/orientation.cmake OPTIONAL)   # portable Mahony & siblings, AHRS node, broad_eval
include(cmake/navigation.cmake OPTIONAL)    # INS/GPS/baro error-state filter and its node
include(cmake/aided_attitude.cmake OPTIONAL)  # imu/data's source: AHRS alone or GPS-aided
include(cmake/calibration.cmake OPTIONAL)   # calibration math and tools
include(cmake/bench.cmake OPTIONAL)       # Google Benchmark of the filters (make bench)
include(cmake/nodelets.cmake OPTIONAL)    # AHRS, navigation, latency probe as nodelets
include(cmake/imu_stack.cmake OPTIONAL)   # the whole stack in one process, one thread
