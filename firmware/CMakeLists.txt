# The board's firmware on the host: the portable firmware sources (drivers, emulation
# link, command reader, board loop) built as a library for the gtests against the
# chips' register models, and the sensor server (the four chips' register maps fed by
# the virtual board's sensor models) that QEMU's USART2 talks to. The Cortex-M4F images
# are built by firmware/Makefile (`make firmware`).
cmake_minimum_required(VERSION 3.16)
project(imu_board_firmware)
find_package(catkin REQUIRED)
catkin_package()

set(IMU_FIRMWARE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(IMU_FIRMWARE_CORE_INCLUDES
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${IMU_FIRMWARE_ROOT}/imu_fusion/include
  ${IMU_FIRMWARE_ROOT}/baro_altitude/include
  ${IMU_FIRMWARE_ROOT}/imu_board_driver/include)

# The portable sources, exactly the files the image compiles (firmware/Makefile).
add_library(imu_board_firmware_core
  src/adxl345.cpp
  src/itg3200.cpp
  src/hmc5883l.cpp
  src/bmp085.cpp
  src/emu_link.cpp
  src/emu_i2c_bus.cpp
  src/command_reader.cpp
  src/board_loop.cpp)
target_include_directories(imu_board_firmware_core PUBLIC ${IMU_FIRMWARE_CORE_INCLUDES})
target_link_libraries(imu_board_firmware_core PUBLIC imu_board_codec)
target_compile_options(imu_board_firmware_core PRIVATE -Wall -Wextra)

# Register models of the chips (tests and server).
add_library(imu_board_firmware_models host/chip_models.cpp host/sensor_service.cpp)
target_include_directories(imu_board_firmware_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host)
target_link_libraries(imu_board_firmware_models PUBLIC imu_board_firmware_core imu_board_sim)

# sensor_server --port PTY|--socket PATH: serves QEMU's USART2.
add_executable(sensor_server host/sensor_server.cpp)
target_link_libraries(sensor_server imu_board_firmware_models)
set_target_properties(sensor_server PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# filter_replay: the on-board filter on the host, over board/raw samples (rostest).
add_executable(filter_replay host/filter_replay.cpp)
target_include_directories(filter_replay PRIVATE ${IMU_FIRMWARE_CORE_INCLUDES})
set_target_properties(filter_replay PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS sensor_server filter_replay RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The Cortex-M4F images (firmware/Makefile) into the devel space, where
# scripts/emulated_board.py finds them; a build without the ARM toolchain says so.
find_program(IMU_FIRMWARE_ARM_CXX arm-none-eabi-g++)
if(IMU_FIRMWARE_ARM_CXX)
  add_custom_target(imu_board_firmware_images ALL
    COMMAND make --no-print-directory -s -C ${CMAKE_CURRENT_SOURCE_DIR}
            OUT=${CATKIN_DEVEL_PREFIX}/share/${PROJECT_NAME}/image
    COMMENT "imu_board_firmware: Cortex-M4F images"
    VERBATIM)
else()
  message(STATUS "imu_board_firmware: arm-none-eabi-g++ not found, no firmware images (the emulated-board test skips)")
endif()

if(CATKIN_ENABLE_TESTING)
  foreach(t test_firmware_drivers test_firmware_link test_firmware_commands test_firmware_loop)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} imu_board_firmware_models imu_board_codec gtest_main)
    endif()
  endforeach()
  if(TARGET test_firmware_commands)
    target_link_libraries(test_firmware_commands imu_board_codec)
  endif()
endif()
