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
            include/baro_altitude/scalar_math.h
    COMMENT "baro_altitude: building the altitude core for Cortex-M4F")
  add_custom_target(baro_altitude_core_cortex_m4 ALL DEPENDS ${_baro_arm_obj})
endif()

install(TARGETS baro_altitude_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_altitude_core test_altitude_simulation)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} baro_altitude_core gtest_main)
    endif()
  endforeach()
endif()
