cmake_minimum_required(VERSION 3.16)
project(imu_fusion)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_srvs sensor_msgs geometry_msgs nav_msgs tf2 tf2_ros tf2_geometry_msgs tf2_msgs
  diagnostic_updater dynamic_reconfigure nodelet pluginlib imu_stack_msgs)
find_package(Eigen3 REQUIRED)

# dynamic_reconfigure configs must be generated before catkin_package().
include(cmake/reconfigure.cmake)

# The node classes are exported for the single-process imu_stack (package imu_stack).
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES imu_fusion_ahrs_ros imu_fusion_navigation_ros imu_fusion_latency_probe
  CATKIN_DEPENDS roscpp std_srvs sensor_msgs geometry_msgs nav_msgs tf2 tf2_ros tf2_msgs
                 diagnostic_updater dynamic_reconfigure imu_stack_msgs
  DEPENDS EIGEN3)

set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

include(cmake/orientation.cmake)      # portable Mahony & siblings, AHRS node, broad_eval
include(cmake/navigation.cmake)       # INS/GPS/baro error-state filter and its node
include(cmake/aided_attitude.cmake)   # imu/data's source: AHRS alone or GPS-aided
include(cmake/calibration.cmake)      # calibration math and tools
include(cmake/bench.cmake)            # Google Benchmark of the filters (make bench)
include(cmake/nodelets.cmake)         # AHRS, navigation, latency probe as nodelets
