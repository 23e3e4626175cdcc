# imu_stack: the driver and every estimator in one process, served on the driver's
# reader thread (src/imu_stack_main.cpp; launch single_process:=true). It links the
# classes the separate nodes run, one library per package.
# Included from imu_fusion/CMakeLists.txt after orientation.cmake, navigation.cmake and
# nodelets.cmake (the bench's latency probe, ~latency_probe).
if(TARGET imu_fusion_ahrs_ros AND TARGET imu_fusion_navigation_ros AND TARGET imu_board_driver_ros
   AND TARGET baro_altitude_ros AND TARGET gps_nmea_bridge_ros AND TARGET imu_fusion_latency_probe)
  add_executable(imu_stack src/imu_stack_main.cpp)
  target_link_libraries(imu_stack imu_fusion_ahrs_ros imu_fusion_navigation_ros
    imu_board_driver_ros baro_altitude_ros gps_nmea_bridge_ros imu_fusion_latency_probe)
  add_dependencies(imu_stack ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
  install(TARGETS imu_stack RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
