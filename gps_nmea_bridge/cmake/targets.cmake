# gps_nmea_bridge targets: the ROS-free parser library, nmea_dump, the node, tests and
# the benchmark.

add_library(gps_nmea_parser
  src/frame.cpp
  src/field_parse.cpp
  src/sentences.cpp
  src/sentence_parser.cpp
  src/epoch_assembler.cpp
  src/fix_json.cpp
  src/log_reader.cpp
  src/navsat_conversion.cpp
  src/geoid_separation.cpp
  src/serial_line.cpp)
target_include_directories(gps_nmea_parser PUBLIC include)

add_executable(nmea_dump src/nmea_dump.cpp)
target_link_libraries(nmea_dump gps_nmea_parser)
# In the devel space's bin/ where scripts/nmea_dump looks for it.
set_target_properties(nmea_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/bin)

# Data tests find the recordings through this definition (the environment variable
# IMU_STACK_DATA_DIR wins at run time).
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(gps_nmea_parser_test test/test_parser.cpp test/test_epochs.cpp
    test/test_navsat_conversion.cpp)
  if(TARGET gps_nmea_parser_test)
    target_link_libraries(gps_nmea_parser_test gps_nmea_parser gtest_main)
  endif()
  catkin_add_gtest(gps_nmea_serial_line_test test/test_serial_line.cpp)
  if(TARGET gps_nmea_serial_line_test)
    target_link_libraries(gps_nmea_serial_line_test gps_nmea_parser util gtest_main)
  endif()
  catkin_add_gtest(gps_nmea_real_logs_test test/test_real_logs.cpp)
  if(TARGET gps_nmea_real_logs_test)
    target_link_libraries(gps_nmea_real_logs_test gps_nmea_parser gtest_main)
    target_compile_definitions(gps_nmea_real_logs_test PRIVATE
      IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
  endif()
endif()

# Sentences parsed per second (Google Benchmark); built, not registered as a test.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(gps_nmea_bench test/bench_nmea.cpp)
  target_link_libraries(gps_nmea_bench gps_nmea_parser benchmark::benchmark)
  target_compile_definitions(gps_nmea_bench PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
  set_target_properties(gps_nmea_bench PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME})
endif()

# The node: thin ROS layer over the library. GeographicLib's Geoid fills in the geoid
# separation for receivers that do not send it (when a geoid model is installed).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
# The class (GpsBridgeRos) is compiled once into gps_nmea_bridge_ros, linked by the
# node, the nodelet and the single-process imu_stack.
add_library(gps_nmea_bridge_ros src/gps_bridge_ros.cpp)
target_include_directories(gps_nmea_bridge_ros PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(gps_nmea_bridge_ros PUBLIC gps_nmea_parser ${catkin_LIBRARIES}
  ${GeographicLib_LIBRARIES} pthread)
add_dependencies(gps_nmea_bridge_ros ${catkin_EXPORTED_TARGETS})
install(TARGETS gps_nmea_bridge_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
add_executable(gps_nmea_bridge_node src/gps_nmea_bridge_node.cpp)
target_link_libraries(gps_nmea_bridge_node gps_nmea_bridge_ros)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/log_through_node.test DEPENDENCIES gps_nmea_bridge_node nmea_dump)
  add_rostest(test/skytraq_log_through_node.test DEPENDENCIES gps_nmea_bridge_node nmea_dump)
  add_rostest(test/serial_reconnect.test DEPENDENCIES gps_nmea_bridge_node)
  add_rostest(test/heading_through_node.test DEPENDENCIES gps_nmea_bridge_node)
  # End to end with the virtual board (targets of imu_board_driver).
  add_rostest(test/virtual_board_gps.test
    DEPENDENCIES gps_nmea_bridge_node virtual_board board_driver_node)
endif()

# libFuzzer target over the whole decoding chain (issue 10's `make fuzz` can run it):
# configure with CMAKE_CXX_COMPILER=clang++ and -DGPS_NMEA_FUZZ=ON; seed it with the
# logs in ${IMU_STACK_DATA_DIR}/nmea.
option(GPS_NMEA_FUZZ "build the gps_nmea_fuzz libFuzzer target (clang only)" OFF)
if(GPS_NMEA_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_executable(gps_nmea_fuzz test/fuzz_nmea_stream.cpp)
  target_link_libraries(gps_nmea_fuzz gps_nmea_parser)
  target_compile_options(gps_nmea_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(gps_nmea_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
