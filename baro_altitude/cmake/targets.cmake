# baro_altitude targets: the portable altitude core, the ULog reader and the
# comparison tool on real PX4 data, the node, and their tests.
# Included from baro_altitude/CMakeLists.txt after catkin_package().

# Portable core (header templates; this library holds the float and double instantiations).
add_library(baro_altitude_core src/altitude_core.cpp)
target_include_directories(baro_altitude_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(baro_altitude_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Proof that the core builds for the board's Cortex-M4F (system.md): compile the
# instantiations with the bare-metal toolchain when it is installed.
find_program(BARO_ALTITUDE_ARM_CXX arm-none-eabi-g++)
if(BARO_ALTITUDE_ARM_CXX)
  set(_baro_arm_obj ${CMAKE_CURRENT_BINARY_DIR}/altitude_core_cortex_m4.o)
  add_custom_command(OUTPUT ${_baro_arm_obj}
    COMMAND ${BARO_ALTITUDE_ARM_CXX} -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
            -fno-exceptions -fno-rtti -Os -std=c++17 -Wall -Wextra -Werror
            -I${CMAKE_CURRENT_SOURCE_DIR}/include
            -c ${CMAKE_CURRENT_SOURCE_DIR}/src/altitude_core.cpp -o ${_baro_arm_obj}
    DEPENDS src/altitude_core.cpp
            include/baro_altitude/altitude_estimator.h include/baro_altitude/kalman_altitude.h
            include/baro_altitude/hdop_weighted_blend.h include/baro_altitude/baro_reference.h
            include/baro_altitude/isa_atmosphere.h include/baro_altitude/input_check.h
            include/baro_altitude/scalar_math.h include/baro_altitude/vertical_acceleration.h
    COMMENT "baro_altitude: building the altitude core for Cortex-M4F")
  add_custom_target(baro_altitude_core_cortex_m4 ALL DEPENDS ${_baro_arm_obj})
endif()

# Host-only: PX4 ULog reader and the replay/comparison with EKF2 on real data.
add_library(baro_altitude_ulog src/ulog_reader.cpp src/ulog_altitude_compare.cpp)
target_link_libraries(baro_altitude_ulog baro_altitude_core)
set_target_properties(baro_altitude_ulog PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ulog_altitude_compare FILE.ulg: built into the devel space's bin/ so that
# `rosrun baro_altitude ulog_altitude_compare` finds only the wrapper
# scripts/ulog_altitude_compare, which execs this binary.
add_executable(ulog_altitude_compare src/ulog_altitude_compare_main.cpp)
target_link_libraries(ulog_altitude_compare baro_altitude_ulog)
set_target_properties(ulog_altitude_compare PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_BIN_DESTINATION})

# The node: thin ROS wiring around the core. The class (BaroAltitudeRos) is compiled
# once into baro_altitude_ros, linked by the node, the nodelet and the single-process imu_stack.
add_library(baro_altitude_ros src/baro_altitude_ros.cpp)
target_link_libraries(baro_altitude_ros PUBLIC baro_altitude_core ${catkin_LIBRARIES})
add_dependencies(baro_altitude_ros ${catkin_EXPORTED_TARGETS})
add_executable(baro_altitude_node src/baro_altitude_node.cpp)
target_link_libraries(baro_altitude_node baro_altitude_ros)

install(TARGETS baro_altitude_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS baro_altitude_node
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS baro_altitude_core baro_altitude_ulog ulog_altitude_compare
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(PROGRAMS scripts/ulog_altitude_compare DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# Google Benchmark of the core (issue 11: `make bench` runs it; never a timed test).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_altitude bench/bench_altitude.cpp)
  target_link_libraries(bench_altitude baro_altitude_core benchmark::benchmark)
  set_target_properties(bench_altitude PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

if(CATKIN_ENABLE_TESTING)
  foreach(t test_altitude_core test_altitude_simulation test_altitude_vertical test_reference_request)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} baro_altitude_core gtest_main)
    endif()
  endforeach()
  catkin_add_gtest(test_ulog_altitude test/test_ulog_altitude.cpp)
  if(TARGET test_ulog_altitude)
    target_link_libraries(test_ulog_altitude baro_altitude_ulog gtest_main)
    target_compile_definitions(test_ulog_altitude PRIVATE IMU_STACK_DATA_DIR="${IMU_STACK_DATA_DIR}")
  endif()
  find_package(rostest REQUIRED)
  add_rostest(test/baro_altitude_node.test
    DEPENDENCIES baro_altitude_node imu_stack_msgs_generate_messages_py)
  add_rostest(test/baro_altitude_geoid.test
    DEPENDENCIES baro_altitude_node imu_stack_msgs_generate_messages_py)
  add_rostest(test/baro_altitude_reference.test
    DEPENDENCIES baro_altitude_node imu_stack_msgs_generate_messages_py)
endif()
