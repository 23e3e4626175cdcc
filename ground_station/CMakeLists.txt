cmake_minimum_required(VERSION 3.16)
project(ground_station)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  roscpp roslib rosgraph_msgs sensor_msgs geometry_msgs nav_msgs diagnostic_msgs std_msgs
  imu_stack_msgs gps_nmea_bridge)
# Boost.Beast and Boost.Asio are header-only in 1.74; system for error_code.
find_package(Boost REQUIRED COMPONENTS system)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ground_station_core
  CATKIN_DEPENDS roscpp roslib rosgraph_msgs sensor_msgs geometry_msgs nav_msgs diagnostic_msgs
    imu_stack_msgs gps_nmea_bridge)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: JSON, state encoding, bounds, origin check, static paths, attitude math,
# the Beast server and the rosbag child process.
add_library(ground_station_core
  src/json.cpp
  src/state.cpp
  src/attitude.cpp
  src/http_util.cpp
  src/server.cpp
  src/recorder.cpp)
target_include_directories(ground_station_core PUBLIC include)
target_include_directories(ground_station_core SYSTEM PUBLIC ${Boost_INCLUDE_DIRS})
target_link_libraries(ground_station_core Boost::system Threads::Threads)

# The thin node.
add_executable(ground_station_node src/ground_station_node.cpp src/ground_station_ros.cpp)
add_dependencies(ground_station_node ${catkin_EXPORTED_TARGETS})
target_link_libraries(ground_station_node ground_station_core ${catkin_LIBRARIES})

install(TARGETS ground_station_core ground_station_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/ground_station/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
# The page: from the devel space $(find ground_station) is this source folder, so the
# default www_root (<package path>/www) is found there; installed, it goes to share/.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/www)
  install(DIRECTORY www DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} PATTERN "node_modules" EXCLUDE)
endif()

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(ground_station_core_test
    test/test_json.cpp test/test_state.cpp test/test_attitude.cpp test/test_http_util.cpp test/test_recorder.cpp
    test/test_server.cpp)
  if(TARGET ground_station_core_test)
    target_link_libraries(ground_station_core_test ground_station_core gtest_main)
  endif()
  find_package(rostest REQUIRED)
  # the whole stack on the virtual board (targets of the other packages; add_dependencies
  # resolves them when the build is generated)
  add_rostest(test/ground_station_node.test DEPENDENCIES ground_station_node virtual_board board_driver_node
    static_frames gps_nmea_bridge_node baro_altitude_node ahrs_node navigation_node)
  # The page's browser test (ground_station/test/browser, written with the page).
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/browser/page.test)
    add_rostest(test/browser/page.test DEPENDENCIES ground_station_node)
  endif()
endif()
