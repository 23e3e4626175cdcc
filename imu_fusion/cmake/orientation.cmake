# Orientation: the portable filter core (header-only templates + explicit
# instantiations), the host-side runtime selection, BROAD evaluation, the AHRS node and
# their tests. Included from imu_fusion/CMakeLists.txt after catkin_package().

# Data directory for tests on real recordings; the environment variable wins.
if(DEFINED ENV{IMU_STACK_DATA_DIR})
  set(IMU_FUSION_ORIENT_DATA_DIR "$ENV{IMU_STACK_DATA_DIR}")
else()
  set(IMU_FUSION_ORIENT_DATA_DIR "${IMU_STACK_DATA_DIR}")
endif()

add_library(imu_fusion_orientation
  src/orientation_core.cpp
  src/orientation_filter.cpp
  src/broad_trial.cpp)
target_include_directories(imu_fusion_orientation PUBLIC include)

add_executable(broad_eval_core src/broad_eval_main.cpp)
target_link_libraries(broad_eval_core imu_fusion_orientation)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_orientation_utils test/test_orientation_utils.cpp)
  target_link_libraries(test_orientation_utils imu_fusion_orientation gtest_main)
  target_compile_definitions(test_orientation_utils PRIVATE
    ORIENTATION_CFG="${CMAKE_CURRENT_SOURCE_DIR}/cfg/Orientation.cfg")
  catkin_add_gtest(test_orientation_filters test/test_orientation_filters.cpp)
  target_link_libraries(test_orientation_filters imu_fusion_orientation gtest_main)
  catkin_add_gtest(test_orientation_forward_accel test/test_orientation_forward_accel.cpp)
  target_link_libraries(test_orientation_forward_accel imu_fusion_orientation gtest_main)
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_orientation_broad test/test_orientation_broad.cpp)
  target_link_libraries(test_orientation_broad imu_fusion_orientation gtest_main)
  target_compile_definitions(test_orientation_broad PRIVATE
    IMU_STACK_DATA_DIR="${IMU_FUSION_ORIENT_DATA_DIR}"
    BROAD_TO_FLAT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/broad_to_flat"
    BROAD_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/broad_flat")
endif()

# The AHRS node. Its class (AhrsRos) is compiled once into imu_fusion_ahrs_ros, linked by
# the node, the nodelet plugin and the single-process imu_stack.
add_library(imu_fusion_ahrs_ros src/ahrs_ros.cpp)
target_link_libraries(imu_fusion_ahrs_ros PUBLIC imu_fusion_orientation ${catkin_LIBRARIES})
add_dependencies(imu_fusion_ahrs_ros ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
add_executable(ahrs_node src/ahrs_node.cpp)
target_link_libraries(ahrs_node imu_fusion_ahrs_ros)
install(TARGETS imu_fusion_ahrs_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS ahrs_node broad_eval_core RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# AHRS rostests: BROAD slice vs broad_eval, upside-down bag, shaken bag. Bags are read
# from the data directory (the checks print SKIPPED when it is absent); the BROAD bag
# is generated at test time under ROS_HOME (the build tree when run by make test).
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/ahrs_broad.test ARGS data_dir:=${IMU_FUSION_ORIENT_DATA_DIR}
              work_dir:=${CMAKE_CURRENT_BINARY_DIR}/ahrs_broad_test DEPENDENCIES ahrs_node broad_eval_core)
  add_rostest(test/ahrs_upside_down.test ARGS data_dir:=${IMU_FUSION_ORIENT_DATA_DIR} DEPENDENCIES ahrs_node)
  add_rostest(test/ahrs_shaken.test ARGS data_dir:=${IMU_FUSION_ORIENT_DATA_DIR} DEPENDENCIES ahrs_node)
  # Synthetic, no data needed: stamps out of order / 60 s back / a gap, clipped
  # accelerometer, a magnet (issue 10).
  add_rostest(test/ahrs_robustness.test DEPENDENCIES ahrs_node)
  add_rostest(test/ahrs_mag_frame.test DEPENDENCIES ahrs_node)
endif()
