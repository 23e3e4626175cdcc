# The repository root is the catkin source space: this file plays the role of the
# toplevel.cmake that `catkin_make` would link into src/. Build with `make build`
# (out of source, into build/ws) rather than calling cmake here by hand.
cmake_minimum_required(VERSION 3.16)
project(imu_stack_workspace)

set(CATKIN_TOPLEVEL TRUE)
# Tells catkin's config that it is loaded by a workspace's top level (it then defines
# catkin_workspace()).
set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin REQUIRED)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)
catkin_workspace()
