# The virtual board: a ROS-free simulation core (flight, sensor models, GPS/NMEA, the
# board's side of the protocol, faults, pty runner, truth CSV), the ROS node
# `virtual_board` around it, the ROS-free `virtual_board_capture` tool, and gtests.
# Included from imu_board_driver/CMakeLists.txt after codec.cmake.

find_package(Eigen3 REQUIRED)
find_library(IMU_SIM_GEOGRAPHICLIB NAMES GeographicLib Geographic REQUIRED)
# Message and bag packages the node needs, found on their own so that the package's
# catkin_LIBRARIES stay as the main CMakeLists.txt made them.
find_package(nav_msgs REQUIRED)
find_package(rosbag REQUIRED)
find_package(rosgraph_msgs REQUIRED)

add_library(imu_board_sim
  src/sim/flight_trajectory.cpp
  src/sim/earth_model.cpp
  src/sim/sensor_models.cpp
  src/sim/nmea_writer.cpp
  src/sim/gps_model.cpp
  src/sim/fault_plan.cpp
  src/sim/output_queue.cpp
  src/sim/board_engine.cpp
  src/sim/calibration_session.cpp
  src/sim/simulated_board.cpp
  src/sim/replay_board.cpp
  src/sim/truth_csv.cpp
  src/sim/pty_link.cpp
  src/sim/board_runner.cpp
  src/sim/sim_options.cpp)
target_include_directories(imu_board_sim PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(imu_board_sim PUBLIC imu_board_codec ${IMU_SIM_GEOGRAPHICLIB})
set_target_properties(imu_board_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ROS-free: frames to a file (or stdout) as fast as possible, truth CSV, true calibration.
add_executable(virtual_board_capture src/sim/capture_main.cpp)
target_link_libraries(virtual_board_capture imu_board_sim)

# The one ROS piece of the core: reading a bag for replay.
add_library(imu_board_sim_bag src/sim/bag_recording.cpp)
target_include_directories(imu_board_sim_bag PUBLIC ${rosbag_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
target_link_libraries(imu_board_sim_bag PUBLIC imu_board_sim ${rosbag_LIBRARIES} ${catkin_LIBRARIES})

add_executable(virtual_board src/virtual_board_node.cpp)
target_include_directories(virtual_board PRIVATE ${nav_msgs_INCLUDE_DIRS} ${rosgraph_msgs_INCLUDE_DIRS})
target_link_libraries(virtual_board imu_board_sim imu_board_sim_bag ${catkin_LIBRARIES})
add_dependencies(virtual_board ${catkin_EXPORTED_TARGETS})

install(TARGETS imu_board_sim imu_board_sim_bag virtual_board virtual_board_capture
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Speed of the simulation core (Google Benchmark); not a test.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(virtual_board_benchmark test/test_sim_benchmark.cpp)
  target_link_libraries(virtual_board_benchmark imu_board_sim benchmark::benchmark)
  set_target_properties(virtual_board_benchmark PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  foreach(t test_sim_trajectory test_sim_sensors test_sim_board test_sim_replay test_sim_runner test_sim_hidden)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/${t}.cpp)
      catkin_add_gtest(${t} test/${t}.cpp)
      if(TARGET ${t})
        target_link_libraries(${t} imu_board_sim gtest_main)
        target_compile_definitions(${t} PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
      endif()
    endif()
  endforeach()
  if(TARGET test_sim_replay)
    target_link_libraries(test_sim_replay imu_board_sim_bag)
  endif()
endif()
