# gps_nmea_bridge as a nodelet (nodelet_plugins.xml) for the stack's nodelet manager
# (launch/stack.launch nodelets:=true). Included from gps_nmea_bridge/CMakeLists.txt.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
add_library(gps_nmea_bridge_nodelet src/gps_bridge_nodelet.cpp src/gps_bridge_ros.cpp)
target_include_directories(gps_nmea_bridge_nodelet PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(gps_nmea_bridge_nodelet gps_nmea_parser ${catkin_LIBRARIES}
  ${GeographicLib_LIBRARIES} pthread)
add_dependencies(gps_nmea_bridge_nodelet ${catkin_EXPORTED_TARGETS})
install(TARGETS gps_nmea_bridge_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
