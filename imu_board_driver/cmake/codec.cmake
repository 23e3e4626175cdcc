# ROS-free frame codec of the board protocol (board-protocol.md): decoder, encoder,
# D-frame fields, command parser; the frame_dump tool; their gtests.
# Included from imu_board_driver/CMakeLists.txt.

add_library(imu_board_codec
  src/data_fields.cpp
  src/frame_decoder.cpp
  src/frame_encoder.cpp
  src/command_parser.cpp
  src/board_estimate.cpp)
target_include_directories(imu_board_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(imu_board_codec PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The encoder is shared with the board firmware (system.md): prove that it builds for
# the Cortex-M4F with the bare-metal toolchain when installed, and that it pulls in
# nothing from the heap, printf or the C++ runtime's exception support.
find_program(IMU_BOARD_ARM_CXX arm-none-eabi-g++)
find_program(IMU_BOARD_ARM_NM arm-none-eabi-nm)
if(IMU_BOARD_ARM_CXX AND IMU_BOARD_ARM_NM)
  set(_codec_arm_obj ${CMAKE_CURRENT_BINARY_DIR}/frame_encoder_cortex_m4.o)
  add_custom_command(OUTPUT ${_codec_arm_obj}
    COMMAND ${IMU_BOARD_ARM_CXX} -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
            -fno-exceptions -fno-rtti -Os -std=c++17 -Wall -Wextra -Werror
            -I${CMAKE_CURRENT_SOURCE_DIR}/include
            -c ${CMAKE_CURRENT_SOURCE_DIR}/src/frame_encoder.cpp -o ${_codec_arm_obj}.tmp
    COMMAND sh -c "if ${IMU_BOARD_ARM_NM} -u ${_codec_arm_obj}.tmp | grep -E 'malloc|free|printf|_Znw|_Zna|_Zdl|_Zda|__cxa'; then echo 'frame_encoder.cpp must not use heap/printf/exceptions' >&2; exit 1; fi"
    COMMAND ${CMAKE_COMMAND} -E rename ${_codec_arm_obj}.tmp ${_codec_arm_obj}
    DEPENDS src/frame_encoder.cpp include/imu_board_driver/frame_encoder.h
    COMMENT "imu_board_driver: building the frame encoder for Cortex-M4F"
    VERBATIM)
  add_custom_target(imu_board_codec_cortex_m4 ALL DEPENDS ${_codec_arm_obj})
endif()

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

# Speed of the codec (Google Benchmark, Debian's libbenchmark-dev); not a test.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(imu_board_codec_benchmark test/test_codec_benchmark.cpp)
  target_link_libraries(imu_board_codec_benchmark imu_board_codec benchmark::benchmark)
  set_target_properties(imu_board_codec_benchmark PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  foreach(t test_codec_decoder test_codec_fields test_codec_encoder test_codec_real_nmea
            test_codec_estimate)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} imu_board_codec gtest_main)
      target_compile_definitions(${t} PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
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
