# The ROS-free cores of the packages and their ROS-free gtests, built from their
# sources with AddressSanitizer + UndefinedBehaviorSanitizer (plain CMake, no catkin);
# with -DSTACK_SANITIZER=thread, ThreadSanitizer over the gtests that run threads
# (STACK_TSAN_TESTS: serial ports, the driver's reader/command pattern).
# Driven by scripts/test_sanitize.sh (`make test-sanitize`); the sources, tools and
# gtests are found in the packages' own cmake files (StackSources.cmake), so a file
# added there is picked up here without an edit.
cmake_minimum_required(VERSION 3.16)
project(imu_stack_sanitize CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  # -O1: the sanitizers' usual trade-off between build/run time and readable reports.
  set(CMAKE_BUILD_TYPE Sanitize)
endif()
# Line tables are all a sanitizer report needs, and build much faster than full -g.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -gline-tables-only")
else()
  set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1")
endif()

get_filename_component(IMU_STACK_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
include(${CMAKE_CURRENT_SOURCE_DIR}/StackSources.cmake)

# Same default as the packages' CMakeLists (CMAKE_SOURCE_DIR there is the repository
# root); the environment variable of the same name wins at run time in the tests.
set(IMU_STACK_DATA_DIR "${IMU_STACK_ROOT}/../shared/data" CACHE PATH "real sensor data for tests")

set(STACK_SANITIZER "address,undefined" CACHE STRING "address,undefined or thread")
set(STACK_TSAN_TESTS "test_serial_port|test_serial_line|test_host_health" CACHE STRING
    "regex of the gtests run under ThreadSanitizer")
# Figure tests whose per-seed assertions hinge on gating decisions that flip with the
# compiler's floating point: test_navigation_vertical's six flights give 0.84 m mean
# height above take-off with g++ -O2 (the catkin build, where it runs) and 1.29 m with
# clang -O1. Its code still runs here through test_navigation_sim.
set(STACK_SANITIZE_SKIP_TESTS "test_navigation_vertical" CACHE STRING
    "regex of the gtests not run under AddressSanitizer")
if(STACK_SANITIZER STREQUAL "thread")
  set(STACK_SANITIZE_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
else()
  set(STACK_SANITIZE_FLAGS -fsanitize=${STACK_SANITIZER} -fno-omit-frame-pointer
      -fno-sanitize-recover=all)
endif()
add_compile_options(${STACK_SANITIZE_FLAGS} -Wall -Wextra)
# The packages built: all; under ThreadSanitizer those whose cores run threads (serial
# ports), the others being single-threaded.
set(STACK_BUILT_PACKAGES ${IMU_STACK_PACKAGES})
if(STACK_SANITIZER STREQUAL "thread")
  set(STACK_BUILT_PACKAGES imu_board_driver gps_nmea_bridge)
endif()
add_link_options(-fsanitize=${STACK_SANITIZER})

find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED)
find_library(STACK_GEOGRAPHICLIB NAMES GeographicLib Geographic REQUIRED)

set(_includes ${EIGEN3_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
foreach(pkg ${IMU_STACK_PACKAGES})
  list(APPEND _includes ${IMU_STACK_ROOT}/${pkg}/include)
endforeach()
include_directories(${_includes})

# One static library per package with every ROS-free library source; a test links all
# of them and takes the objects it needs.
set(STACK_LIBS "")
foreach(pkg ${STACK_BUILT_PACKAGES})
  stack_library_sources(${pkg} _srcs)
  if(_srcs)
    add_library(san_${pkg} STATIC ${_srcs})
    list(APPEND STACK_LIBS san_${pkg})
    list(LENGTH _srcs _n)
    message(STATUS "sanitize: ${pkg}: ${_n} library sources")
  endif()
endforeach()
set(STACK_LINK -Wl,--start-group ${STACK_LIBS} -Wl,--end-group
    yaml-cpp ${STACK_GEOGRAPHICLIB} util Threads::Threads)

# ROS-free tools some gtests run (frame_dump, calibrate_tool, ...): built on demand.
set(STACK_TOOLS "")
foreach(pkg ${STACK_BUILT_PACKAGES})
  stack_tools(${pkg} T)
  foreach(exe IN LISTS T_NAMES)
    add_executable(${exe} EXCLUDE_FROM_ALL ${T_${exe}})
    target_link_libraries(${exe} ${STACK_LINK})
    list(APPEND STACK_TOOLS ${exe})
  endforeach()
endforeach()

# Compile definitions the packages give their gtests (see their cmake files). Every
# gtest gets all of them; a tool named in one is built before the tests.
set(STACK_TEST_DEFINITIONS
  IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}"
  IMU_BOARD_CALIBRATION_YAML="${IMU_STACK_ROOT}/config/calibration.yaml"
  CALIBRATE_SCRIPT="${IMU_STACK_ROOT}/imu_fusion/scripts/calibrate"
  BROAD_TO_FLAT="${IMU_STACK_ROOT}/imu_fusion/scripts/broad_to_flat"
  BROAD_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/broad_flat"
  ORIENTATION_CFG="${IMU_STACK_ROOT}/imu_fusion/cfg/Orientation.cfg"
  NAVIGATION_CFG="${IMU_STACK_ROOT}/imu_fusion/cfg/Navigation.cfg")
set(_tool_defs frame_dump FRAME_DUMP_BIN calibrate_tool CALIBRATE_TOOL)
set(_tool_deps "")
while(_tool_defs)
  list(POP_FRONT _tool_defs _exe _def)
  if(TARGET ${_exe})
    list(APPEND STACK_TEST_DEFINITIONS ${_def}="$<TARGET_FILE:${_exe}>")
    list(APPEND _tool_deps ${_exe})
  endif()
endwhile()

# The fuzzers' regression inputs replayed under the sanitizers (test/fuzz/).
set(STACK_FUZZ_DIR ${IMU_STACK_ROOT}/test/fuzz)

set(STACK_GTESTS "")
foreach(pkg ${STACK_BUILT_PACKAGES})
  stack_gtests(${pkg} _tests)
  foreach(src IN LISTS _tests)
    get_filename_component(stem ${src} NAME_WE)
    if(STACK_SANITIZER STREQUAL "thread" AND NOT stem MATCHES "^(${STACK_TSAN_TESTS})$")
      continue()
    endif()
    if(NOT STACK_SANITIZER STREQUAL "thread" AND stem MATCHES "^(${STACK_SANITIZE_SKIP_TESTS})$")
      message(STATUS "sanitize: ${pkg}/${stem} not run here (figures compiler-dependent, see above)")
      continue()
    endif()
    set(t ${pkg}__${stem})
    add_executable(${t} ${src})
    target_compile_definitions(${t} PRIVATE ${STACK_TEST_DEFINITIONS})
    file(STRINGS ${src} _own_main REGEX "^[ \t]*int[ \t]+main[ \t]*\\(")
    if(_own_main)
      target_link_libraries(${t} ${STACK_LINK} GTest::GTest)
    else()
      target_link_libraries(${t} ${STACK_LINK} GTest::GTest GTest::Main)
    endif()
    if(_tool_deps)
      add_dependencies(${t} ${_tool_deps})
    endif()
    list(APPEND STACK_GTESTS ${t})
  endforeach()
endforeach()

# The ground station's parsers (not its server), for its fuzz targets' regressions.
stack_library_sources(ground_station _gs_srcs LIBRARIES ground_station_core)
list(FILTER _gs_srcs EXCLUDE REGEX "/(server|recorder)\\.cpp$")
add_library(san_ground_station_parsers STATIC ${_gs_srcs})
target_include_directories(san_ground_station_parsers PUBLIC ${IMU_STACK_ROOT}/ground_station/include)

# Replays every file in test/fuzz/regressions/<target>/ through the fuzz target's code.
foreach(f fuzz_frame_decoder fuzz_nmea_parser fuzz_calibration_loader fuzz_stamp_mapper
    fuzz_ground_station_request fuzz_json_writer fuzz_ulog_reader fuzz_csv_table)
  if(EXISTS ${STACK_FUZZ_DIR}/${f}.cpp AND NOT STACK_SANITIZER STREQUAL "thread")
    set(t fuzz__${f}_regressions)
    add_executable(${t} ${STACK_FUZZ_DIR}/${f}.cpp ${STACK_FUZZ_DIR}/regression_main.cpp)
    target_compile_definitions(${t} PRIVATE
      FUZZ_REGRESSION_DIR="${STACK_FUZZ_DIR}/regressions/${f}")
    target_link_libraries(${t} san_ground_station_parsers ${STACK_LINK} GTest::GTest)
    list(APPEND STACK_GTESTS ${t})
  endif()
endforeach()

list(LENGTH STACK_GTESTS _n)
message(STATUS "sanitize: ${_n} gtest executables")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gtests.txt "")
foreach(t ${STACK_GTESTS})
  file(APPEND ${CMAKE_CURRENT_BINARY_DIR}/gtests.txt "${t}\n")
endforeach()
