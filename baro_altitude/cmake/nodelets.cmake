# baro_altitude as a nodelet (nodelet_plugins.xml) for the stack's nodelet manager
# (launch/stack.launch nodelets:=true). Included from baro_altitude/CMakeLists.txt.
add_library(baro_altitude_nodelet src/baro_altitude_nodelet.cpp)
target_link_libraries(baro_altitude_nodelet baro_altitude_ros)
install(TARGETS baro_altitude_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
