# Whole-stack rostests: the launch files of launch/ with the virtual board, checked from
# the outside like a user would. The node-level tests live in each package.
cmake_minimum_required(VERSION 3.16)
project(imu_stack_tests)
find_package(catkin REQUIRED)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB stack_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/stack/*.test)
  file(GLOB view_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/view/*.test)
  foreach(t ${stack_tests} ${view_tests})
    add_rostest(${t})
  endforeach()
  # Faults, nothing lost, security (issue 10): one rostest per file in faults/.
  file(GLOB fault_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/faults/*.test)
  foreach(t ${fault_tests})
    add_rostest(${t})
  endforeach()
  # Record with record.launch, replay with replay.launch: the same estimates (issue 9).
  file(GLOB replay_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/replay/*.test)
  foreach(t ${replay_tests})
    add_rostest(${t})
  endforeach()
  # make eval's pipeline on one short seed (scripts/eval.py, issue 18).
  file(GLOB eval_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.test)
  foreach(t ${eval_tests})
    add_rostest(${t})
  endforeach()
  # The Cortex-M4F image under QEMU against the host build (issue 8, scripts/mcu.sh).
  file(GLOB mcu_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/mcu/*.test)
  foreach(t ${mcu_tests})
    add_rostest(${t})
  endforeach()
  # The test counter itself (scripts/test_summary.py): no ROS graph, so no rostest.
  catkin_run_tests_target("rosunit" "test_summary" "rosunit-test_summary.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_summary_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-test_summary.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tools)
  # Each parameter documented once: the code against the READMEs, config/*.yaml and
  # Orientation.cfg (test/docs). No ROS graph either.
  catkin_run_tests_target("rosunit" "parameter_docs" "rosunit-parameter_docs.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/parameter_docs_check.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-parameter_docs.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/docs)
  # The board's firmware under QEMU with the sensor server, through board.launch (issue 19).
  file(GLOB firmware_tests RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/*.test)
  foreach(t ${firmware_tests})
    add_rostest(${t})
  endforeach()
endif()
