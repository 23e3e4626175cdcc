<!-- Records every topic of the stack into a bag: roslaunch launch/record.launch bag:=/tmp/flight.bag -->
<launch>
  <arg name="bag" default="$(env PWD)/imu_stack.bag"/>
  <node pkg="rosbag" type="record" name="record" args="-a -O $(arg bag) --lz4 -x '(.*)/rosout(.*)'"/>
</launch>
