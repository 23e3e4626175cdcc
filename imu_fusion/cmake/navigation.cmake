# INS/GPS/baro navigation: ROS-free error-state filter core, its node, and tests.
# Included by imu_fusion/CMakeLists.txt after catkin_package().

# GeographicLib: Debian ships a find module (not a config) under /usr/share/cmake.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(Boost REQUIRED)   # header-only: boost::math chi-square quantiles

add_library(imu_fusion_navigation
  src/navigation/nav_types.cpp
  src/navigation/error_state_filter.cpp
  src/navigation/local_datum.cpp
  src/navigation/odom_frame.cpp
  src/navigation/navigator.cpp)
target_include_directories(imu_fusion_navigation PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_link_libraries(imu_fusion_navigation PUBLIC ${GeographicLib_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  # Simulated flights with truth: accuracy, consistency, outage, outliers, bad input.
  catkin_add_gtest(test_navigation_sim test/test_navigation_sim.cpp)
  if(TARGET test_navigation_sim)
    target_link_libraries(test_navigation_sim imu_fusion_navigation)
  endif()
endif()
