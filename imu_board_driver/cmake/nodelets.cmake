# The driver and static_frames as nodelets (nodelet_plugins.xml): the classes the
# executables run (library imu_board_driver_ros, cmake/driver_node.cmake) wrapped in a
# plugin for a nodelet manager (launch/board.launch nodelets:=true). Included from imu_board_driver/CMakeLists.txt.
add_library(imu_board_driver_nodelets src/board_driver_nodelet.cpp)
target_link_libraries(imu_board_driver_nodelets imu_board_driver_ros)
install(TARGETS imu_board_driver_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
