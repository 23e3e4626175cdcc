# ROS-free driver core: calibration (yaml-cpp), board clock -> host stamps, POSIX serial
# port; their gtests. Included from imu_board_driver/CMakeLists.txt.

find_package(yaml-cpp REQUIRED)  # Debian's libyaml-cpp-dev

add_library(imu_board_core
  src/calibration.cpp
  src/stamp_mapper.cpp
  src/serial_port.cpp
  src/host_clock.cpp
  src/sensor_watch.cpp)
target_include_directories(imu_board_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debian 12's yaml-cpp 0.7 config defines the yaml-cpp target (and YAML_CPP_LIBRARIES).
target_link_libraries(imu_board_core PUBLIC yaml-cpp)
set_target_properties(imu_board_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS imu_board_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_calibration test/test_calibration.cpp)
  if(TARGET test_calibration)
    target_link_libraries(test_calibration imu_board_core gtest_main)
    target_compile_definitions(test_calibration PRIVATE
      IMU_BOARD_CALIBRATION_YAML="${CMAKE_CURRENT_SOURCE_DIR}/../config/calibration.yaml")
  endif()
  catkin_add_gtest(test_stamp_mapper test/test_stamp_mapper.cpp)
  if(TARGET test_stamp_mapper)
    target_link_libraries(test_stamp_mapper imu_board_core gtest_main)
  endif()
  catkin_add_gtest(test_host_health test/test_host_health.cpp)
  if(TARGET test_host_health)
    target_link_libraries(test_host_health imu_board_core gtest_main)
  endif()
  catkin_add_gtest(test_serial_port test/test_serial_port.cpp)
  if(TARGET test_serial_port)
    target_link_libraries(test_serial_port imu_board_core util gtest_main)
  endif()
endif()
