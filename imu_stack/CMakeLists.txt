# imu_stack: the driver and every estimator in one process, served on the driver's
# reader thread (src/imu_stack_main.cpp; launch single_process:=true). It links the
# classes the separate nodes run, one library per package, and the bench's latency
# probe (imu_fusion_latency_probe, ~latency_probe).
cmake_minimum_required(VERSION 3.16)
project(imu_stack)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp imu_board_driver gps_nmea_bridge baro_altitude imu_fusion)
find_package(Eigen3 REQUIRED)

catkin_package()

set(IMU_STACK_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "real sensor data for tests")
include_directories(${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

add_executable(imu_stack src/imu_stack_main.cpp)
target_link_libraries(imu_stack ${catkin_LIBRARIES})
add_dependencies(imu_stack ${catkin_EXPORTED_TARGETS})
install(TARGETS imu_stack RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # End to end: imu_fusion's scripts/calibrate -> calibrate_tool -> YAML ->
  # imu_board_driver's loader (both packages, so here).
  catkin_add_gtest(test_calibration_cli test/test_calibration_cli.cpp)
  if(TARGET test_calibration_cli)
    target_link_libraries(test_calibration_cli imu_board_core)
    add_dependencies(test_calibration_cli calibrate_tool)
    target_compile_definitions(test_calibration_cli PRIVATE
      IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}"
      CALIBRATE_TOOL="$<TARGET_FILE:calibrate_tool>"
      CALIBRATE_SCRIPT="${imu_fusion_SOURCE_PREFIX}/scripts/calibrate")
  endif()
endif()
