# gps_nmea_bridge targets: the ROS-free parser library, nmea_dump, the node, tests and
# the benchmark.

add_library(gps_nmea_parser
  src/frame.cpp
  src/field_parse.cpp
  src/sentences.cpp
  src/sentence_parser.cpp
  src/epoch_assembler.cpp
  src/fix_json.cpp
  src/log_reader.cpp)
target_include_directories(gps_nmea_parser PUBLIC include)

add_executable(nmea_dump src/nmea_dump.cpp)
target_link_libraries(nmea_dump gps_nmea_parser)
# In the devel space's bin/ where scripts/nmea_dump looks for it.
set_target_properties(nmea_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/bin)

# Data tests find the recordings through this definition (the environment variable
# IMU_STACK_DATA_DIR wins at run time).
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(gps_nmea_parser_test test/test_parser.cpp test/test_epochs.cpp)
  if(TARGET gps_nmea_parser_test)
    target_link_libraries(gps_nmea_parser_test gps_nmea_parser gtest_main)
  endif()
  catkin_add_gtest(gps_nmea_real_logs_test test/test_real_logs.cpp)
  if(TARGET gps_nmea_real_logs_test)
    target_link_libraries(gps_nmea_real_logs_test gps_nmea_parser gtest_main)
    target_compile_definitions(gps_nmea_real_logs_test PRIVATE
      IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
  endif()
endif()
