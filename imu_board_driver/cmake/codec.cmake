# ROS-free frame codec of the board protocol (board-protocol.md): decoder, encoder,
# D-frame fields, command parser; the frame_dump tool; their gtests.
# Included from imu_board_driver/CMakeLists.txt.

add_library(imu_board_codec
  src/data_fields.cpp
  src/frame_decoder.cpp
  src/frame_encoder.cpp
  src/command_parser.cpp)
target_include_directories(imu_board_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(imu_board_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)

# frame_dump FILE|-: one JSON line per frame. Built into the devel space's bin/ (on
# PATH after sourcing setup.bash) rather than lib/imu_board_driver/, so that
# `rosrun imu_board_driver frame_dump` finds exactly one program: the wrapper
# scripts/frame_dump, which execs this binary.
add_executable(frame_dump src/frame_dump.cpp)
target_link_libraries(frame_dump imu_board_codec)
set_target_properties(frame_dump PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS imu_board_codec frame_dump
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(PROGRAMS scripts/frame_dump DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_codec_decoder test_codec_fields test_codec_encoder)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} imu_board_codec gtest_main)
    endif()
  endforeach()
  catkin_add_gtest(test_codec_frame_dump test/test_codec_frame_dump.cpp)
  if(TARGET test_codec_frame_dump)
    add_dependencies(test_codec_frame_dump frame_dump)
    target_link_libraries(test_codec_frame_dump gtest_main)
    target_compile_definitions(test_codec_frame_dump PRIVATE
      FRAME_DUMP_BIN="$<TARGET_FILE:frame_dump>")
  endif()
endif()
