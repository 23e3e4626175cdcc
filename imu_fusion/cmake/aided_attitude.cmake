# The attitude imu/data carries: the AHRS's own or the navigation filter's GPS-aided one
# (README "AHRS node", "GPS-aided attitude"). ROS-free, Eigen; linked by the AHRS node's
# class (which selects and blends) and the navigation node's (which offers its attitude).
# Included from imu_fusion/CMakeLists.txt after orientation.cmake and navigation.cmake.

add_library(imu_fusion_aided_attitude src/aided_attitude.cpp)
target_include_directories(imu_fusion_aided_attitude PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(imu_fusion_ahrs_ros PUBLIC imu_fusion_aided_attitude)
target_link_libraries(imu_fusion_navigation_ros PUBLIC imu_fusion_aided_attitude)
install(TARGETS imu_fusion_aided_attitude
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The selection and blend, and the cores of both nodes on simulated fixed-wing flights
  # with coordinated turns: with GPS, in an outage, without GPS.
  catkin_add_gtest(test_aided_attitude test/test_aided_attitude.cpp)
  if(TARGET test_aided_attitude)
    target_link_libraries(test_aided_attitude imu_fusion_aided_attitude imu_fusion_navigation
      imu_fusion_orientation gtest_main)
  endif()
endif()
