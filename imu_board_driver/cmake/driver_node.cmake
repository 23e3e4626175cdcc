# The driver node (ROS wiring around the codec and core) and its rostests.
# Included from imu_board_driver/CMakeLists.txt.

# The ROS classes (BoardDriverRos, StaticFrames), compiled once: the executables, the
# nodelet plugin and the single-process imu_stack (package imu_stack) link this library.
add_library(imu_board_driver_ros src/board_driver_ros.cpp src/static_frames.cpp)
add_dependencies(imu_board_driver_ros ${catkin_EXPORTED_TARGETS})
target_link_libraries(imu_board_driver_ros PUBLIC imu_board_core imu_board_codec ${catkin_LIBRARIES})
install(TARGETS imu_board_driver_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

add_executable(board_driver_node src/board_driver_node.cpp)
target_link_libraries(board_driver_node imu_board_driver_ros)
install(TARGETS board_driver_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Fixed mounting transforms from config/frames.yaml.
add_executable(static_frames src/static_frames_node.cpp)
target_link_libraries(static_frames imu_board_driver_ros)
install(TARGETS static_frames RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  foreach(t driver_virtual_board driver_replay driver_board_restart driver_sim_time_start
            driver_board_estimate driver_board_truth)
    add_rostest(test/${t}.test DEPENDENCIES board_driver_node virtual_board)
  endforeach()
endif()

