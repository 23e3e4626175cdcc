# gps_nmea_bridge as a nodelet (nodelet_plugins.xml) for the stack's nodelet manager
# (launch/stack.launch nodelets:=true). Included from gps_nmea_bridge/CMakeLists.txt.
add_library(gps_nmea_bridge_nodelet src/gps_bridge_nodelet.cpp)
target_link_libraries(gps_nmea_bridge_nodelet gps_nmea_bridge_ros)
install(TARGETS gps_nmea_bridge_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
