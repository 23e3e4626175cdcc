# The AHRS, the navigation filter and the bench's latency probe as nodelets
# (nodelet_plugins.xml), and the probe as an executable (scripts/bench_nodes.py).
# Included from imu_fusion/CMakeLists.txt after orientation.cmake and navigation.cmake.
# The probe (bench/latency_probe.cpp) once, for its executable and the nodelet.
add_library(imu_fusion_latency_probe bench/latency_probe.cpp)
target_link_libraries(imu_fusion_latency_probe PUBLIC ${catkin_LIBRARIES})
add_dependencies(imu_fusion_latency_probe ${catkin_EXPORTED_TARGETS})
install(TARGETS imu_fusion_latency_probe
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

add_library(imu_fusion_nodelets src/fusion_nodelets.cpp)
target_link_libraries(imu_fusion_nodelets
  imu_fusion_ahrs_ros imu_fusion_navigation_ros imu_fusion_latency_probe)
install(TARGETS imu_fusion_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

add_executable(latency_probe bench/latency_probe_main.cpp)
target_link_libraries(latency_probe imu_fusion_latency_probe)
install(TARGETS latency_probe RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
