# The driver node (ROS wiring around the codec and core) and its rostests.
# Included from imu_board_driver/CMakeLists.txt.

if(TARGET imu_board_codec AND TARGET imu_board_core)
  add_executable(board_driver_node src/board_driver_node.cpp src/board_driver_ros.cpp)
  add_dependencies(board_driver_node ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(board_driver_node imu_board_core imu_board_codec ${catkin_LIBRARIES})
  install(TARGETS board_driver_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

  if(CATKIN_ENABLE_TESTING)
    find_package(rostest REQUIRED)
    # The end-to-end tests need the virtual board (cmake/virtual_board.cmake).
    if(TARGET virtual_board)
      foreach(t driver_virtual_board driver_replay driver_board_restart)
        add_rostest(test/${t}.test DEPENDENCIES board_driver_node virtual_board)
      endforeach()
    endif()
  endif()
endif()

# Fixed mounting transforms from config/frames.yaml.
add_executable(static_frames src/static_frames_node.cpp src/static_frames.cpp)
target_link_libraries(static_frames ${catkin_LIBRARIES})
install(TARGETS static_frames RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
