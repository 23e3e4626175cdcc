# The AHRS, the navigation filter and the bench's latency probe as nodelets
# (nodelet_plugins.xml), and the probe as an executable (scripts/bench_nodes.py).
# Included from imu_fusion/CMakeLists.txt after orientation.cmake and navigation.cmake.
if(TARGET imu_fusion_orientation AND TARGET imu_fusion_navigation)
  add_library(imu_fusion_nodelets
    src/fusion_nodelets.cpp src/ahrs_ros.cpp src/navigation_ros.cpp bench/latency_probe.cpp)
  target_link_libraries(imu_fusion_nodelets imu_fusion_orientation imu_fusion_navigation ${catkin_LIBRARIES})
  add_dependencies(imu_fusion_nodelets ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
  install(TARGETS imu_fusion_nodelets
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()

add_executable(latency_probe bench/latency_probe_main.cpp bench/latency_probe.cpp)
target_link_libraries(latency_probe ${catkin_LIBRARIES})
add_dependencies(latency_probe ${catkin_EXPORTED_TARGETS})
install(TARGETS latency_probe RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
