# Every message and service of the stack, in one package that depends on nothing of it,
# so a node depends on the types it uses and not on the package that publishes them.
cmake_minimum_required(VERSION 3.16)
project(imu_stack_msgs)

find_package(catkin REQUIRED COMPONENTS std_msgs geometry_msgs message_generation)

add_message_files(FILES NmeaSentence.msg RawSample.msg Altitude.msg GeoidSeparation.msg)
add_service_files(FILES SendFrame.srv Gather.srv SetPose.srv SetDatum.srv SetReference.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS std_msgs geometry_msgs message_runtime)
