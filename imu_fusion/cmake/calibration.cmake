# Calibration (thesis 3.4): ROS-free math in imu_fusion_calibration, the calibrate_tool
# command line (driven by scripts/calibrate), and the gtests.
# The environment variable IMU_STACK_DATA_DIR wins over the cache variable at run time
# (the tests read getenv first); the compile definition is the fallback.

add_library(imu_fusion_calibration
  src/calibration/ellipsoid_fit.cpp
  src/calibration/magnetometer_calibration.cpp
  src/calibration/still_detection.cpp
  src/calibration/accelerometer_calibration.cpp
  src/calibration/gyroscope_calibration.cpp
  src/calibration/barometer_calibration.cpp
  src/calibration/step_response.cpp
  src/calibration/filter_step_replay.cpp
  src/calibration/csv_table.cpp)
target_include_directories(imu_fusion_calibration PUBLIC include ${EIGEN3_INCLUDE_DIRS})

add_executable(calibrate_tool src/calibration/calibrate_tool.cpp)
target_link_libraries(calibrate_tool imu_fusion_calibration)

install(TARGETS imu_fusion_calibration calibrate_tool
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/calibrate DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(calibration_test
      test_calibration_mag
      test_calibration_accel
      test_calibration_gyro_baro
      test_calibration_step)
    catkin_add_gtest(${calibration_test} test/${calibration_test}.cpp)
    if(TARGET ${calibration_test})
      target_link_libraries(${calibration_test} imu_fusion_calibration)
      target_compile_definitions(${calibration_test} PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
    endif()
  endforeach()
  # The end-to-end test (scripts/calibrate -> YAML -> the driver's loader) is
  # imu_stack's test_calibration_cli: it needs both packages.
endif()
