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
  src/navigation/navigator.cpp
  src/navigation/navigator_control.cpp)
target_include_directories(imu_fusion_navigation PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${EIGEN3_INCLUDE_DIRS} ${GeographicLib_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_link_libraries(imu_fusion_navigation PUBLIC ${GeographicLib_LIBRARIES})

# The node: thin ROS wrapper (parameters, topics, tf, diagnostics, reset service). Its
# class (NavigationRos) is compiled once into imu_fusion_navigation_ros, linked by the
# node, the nodelet plugin and the single-process imu_stack.
add_library(imu_fusion_navigation_ros src/navigation_ros.cpp)
target_link_libraries(imu_fusion_navigation_ros PUBLIC imu_fusion_navigation ${catkin_LIBRARIES})
add_dependencies(imu_fusion_navigation_ros ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
add_executable(navigation_node src/navigation_node.cpp)
target_link_libraries(navigation_node imu_fusion_navigation_ros)
install(TARGETS imu_fusion_navigation imu_fusion_navigation_ros navigation_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Simulated flights with truth: accuracy, consistency, outage, outliers, bad input.
  catkin_add_gtest(test_navigation_sim test/test_navigation_sim.cpp)
  if(TARGET test_navigation_sim)
    target_link_libraries(test_navigation_sim imu_fusion_navigation)
  endif()
  catkin_add_gtest(test_navigation_control test/test_navigation_control.cpp)
  if(TARGET test_navigation_control)
    target_link_libraries(test_navigation_control imu_fusion_navigation gtest_main)
    target_compile_definitions(test_navigation_control PRIVATE
      NAVIGATION_CFG="${CMAKE_CURRENT_SOURCE_DIR}/cfg/Navigation.cfg")
  endif()
  catkin_add_gtest(test_navigation_vertical test/test_navigation_vertical.cpp)
  if(TARGET test_navigation_vertical)
    target_link_libraries(test_navigation_vertical imu_fusion_navigation gtest_main)
  endif()

  # The core over a real bag (rosbag C++ API); skips when the data is absent.
  find_package(rosbag QUIET)
  if(rosbag_FOUND)
    catkin_add_gtest(test_navigation_bag test/test_navigation_bag.cpp)
    if(TARGET test_navigation_bag)
      target_include_directories(test_navigation_bag PRIVATE ${rosbag_INCLUDE_DIRS})
      target_link_libraries(test_navigation_bag imu_fusion_navigation ${rosbag_LIBRARIES} ${catkin_LIBRARIES})
      target_compile_definitions(test_navigation_bag PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
    endif()
  else()
    message(STATUS "imu_fusion: rosbag not found, test_navigation_bag not built")
  endif()

  # The node against a synthetic flight.
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_navigation_node test/navigation.test test/test_navigation_node.cpp)
  if(TARGET test_navigation_node)
    target_link_libraries(test_navigation_node imu_fusion_navigation ${catkin_LIBRARIES})
    add_dependencies(test_navigation_node navigation_node)
  endif()

  # The node's control services against a stationary aircraft.
  add_rostest_gtest(test_navigation_control_node test/navigation_control.test test/test_navigation_control_node.cpp)
  if(TARGET test_navigation_control_node)
    target_link_libraries(test_navigation_control_node imu_fusion_navigation ${catkin_LIBRARIES})
    add_dependencies(test_navigation_control_node navigation_node)
  endif()

  # The Husky bag played through the node (the checker skips when the data is absent).
  if(DEFINED ENV{IMU_STACK_DATA_DIR})
    set(IMU_FUSION_NAV_DATA_DIR "$ENV{IMU_STACK_DATA_DIR}")
  else()
    set(IMU_FUSION_NAV_DATA_DIR "${IMU_STACK_DATA_DIR}")
  endif()
  add_rostest(test/navigation_bag.test ARGS data_dir:=${IMU_FUSION_NAV_DATA_DIR} DEPENDENCIES navigation_node)
endif()
