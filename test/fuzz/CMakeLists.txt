# libFuzzer targets of the stack's parsers and loaders (plain CMake, clang only):
#   fuzz_frame_decoder      board frames (imu_board_codec: decoder, encoder, D fields,
#                           command parser)
#   fuzz_nmea_parser        NMEA logs (gps_nmea_parser), and lines carried in G frames
#   fuzz_calibration_loader calibration YAML (imu_board_core, yaml-cpp)
#   fuzz_stamp_mapper       board/host clock sequences (imu_board_core's stamp mapper)
#   fuzz_ground_station_request  client messages, request paths, Host/Origin, tokens
#                           (ground_station_core)
#   fuzz_json_writer        the ground station's JSON writer driven by arbitrary bytes
#   fuzz_ulog_reader        PX4 ULog files (baro_altitude_ulog)
#   fuzz_csv_table          the calibration tools' CSV recordings (imu_fusion_calibration)
# The libraries are compiled from the packages' own source lists (read from their cmake
# files by ../sanitize/StackSources.cmake) with coverage instrumentation and
# ASan + UBSan. Driven by scripts/fuzz.sh (`make fuzz`).
cmake_minimum_required(VERSION 3.16)
project(imu_stack_fuzz CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz)
endif()
set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only")

get_filename_component(IMU_STACK_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
include(${CMAKE_CURRENT_SOURCE_DIR}/../sanitize/StackSources.cmake)

set(FUZZ_SANITIZERS address,undefined)
set(FUZZ_COMPILE_FLAGS -fsanitize=fuzzer-no-link,${FUZZ_SANITIZERS} -fno-omit-frame-pointer
    -fno-sanitize-recover=all -Wall -Wextra)

find_package(yaml-cpp REQUIRED)
foreach(pkg ${IMU_STACK_PACKAGES})
  include_directories(${IMU_STACK_ROOT}/${pkg}/include)
endforeach()

stack_library_sources(imu_board_driver codec_srcs LIBRARIES imu_board_codec)
stack_library_sources(imu_board_driver core_srcs LIBRARIES imu_board_core)
stack_library_sources(gps_nmea_bridge nmea_srcs LIBRARIES gps_nmea_parser)
add_library(fuzz_imu_board_codec STATIC ${codec_srcs})
add_library(fuzz_imu_board_core STATIC ${core_srcs})
target_link_libraries(fuzz_imu_board_core PUBLIC yaml-cpp)
add_library(fuzz_gps_nmea_parser STATIC ${nmea_srcs})
# Only the parsers of the other libraries: the ground station's Beast server and
# recorder, and the calibration math beside the CSV reader, are not fuzzed here.
stack_library_sources(ground_station gs_srcs LIBRARIES ground_station_core)
list(FILTER gs_srcs EXCLUDE REGEX "/(server|recorder)\\.cpp$")
include_directories(${IMU_STACK_ROOT}/ground_station/include)
stack_library_sources(baro_altitude ulog_srcs LIBRARIES baro_altitude_ulog)
list(FILTER ulog_srcs INCLUDE REGEX "/ulog_reader\\.cpp$")
stack_library_sources(imu_fusion csv_srcs LIBRARIES imu_fusion_calibration)
list(FILTER csv_srcs INCLUDE REGEX "/csv_table\\.cpp$")
foreach(v gs_srcs ulog_srcs csv_srcs)
  if(NOT ${v})
    message(FATAL_ERROR "fuzz: no sources found for ${v}")
  endif()
endforeach()
add_library(fuzz_ground_station_core STATIC ${gs_srcs})
add_library(fuzz_baro_ulog STATIC ${ulog_srcs})
add_library(fuzz_csv_table_lib STATIC ${csv_srcs})
foreach(lib fuzz_imu_board_codec fuzz_imu_board_core fuzz_gps_nmea_parser fuzz_ground_station_core fuzz_baro_ulog
    fuzz_csv_table_lib)
  target_compile_options(${lib} PRIVATE ${FUZZ_COMPILE_FLAGS})
endforeach()

function(add_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${FUZZ_COMPILE_FLAGS})
  target_link_libraries(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${FUZZ_SANITIZERS})
endfunction()
add_fuzz_target(fuzz_frame_decoder fuzz_imu_board_codec)
add_fuzz_target(fuzz_nmea_parser fuzz_gps_nmea_parser fuzz_imu_board_codec)
add_fuzz_target(fuzz_calibration_loader fuzz_imu_board_core)
add_fuzz_target(fuzz_stamp_mapper fuzz_imu_board_core)
add_fuzz_target(fuzz_ground_station_request fuzz_ground_station_core)
add_fuzz_target(fuzz_json_writer fuzz_ground_station_core)
add_fuzz_target(fuzz_ulog_reader fuzz_baro_ulog)
add_fuzz_target(fuzz_csv_table fuzz_csv_table_lib)

# Seed frames come from the virtual board's capture tool (frames as the board sends
# them). scripts/fuzz.sh uses the catkin build's binary when there is one and builds
# this plain (uninstrumented) copy otherwise.
find_package(Eigen3 QUIET)
find_library(FUZZ_GEOGRAPHICLIB NAMES GeographicLib Geographic)
stack_library_sources(imu_board_driver sim_srcs LIBRARIES imu_board_sim imu_board_codec)
stack_tools(imu_board_driver TOOLS)
if(Eigen3_FOUND AND FUZZ_GEOGRAPHICLIB AND
   DEFINED TOOLS_virtual_board_capture)
  add_executable(seed_board_capture EXCLUDE_FROM_ALL ${TOOLS_virtual_board_capture} ${sim_srcs})
  target_include_directories(seed_board_capture PRIVATE ${EIGEN3_INCLUDE_DIRS})
  target_link_libraries(seed_board_capture ${FUZZ_GEOGRAPHICLIB})
endif()
