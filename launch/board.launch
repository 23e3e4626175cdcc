<!-- The stack on a live board: roslaunch launch/board.launch port:=/dev/ttyUSB0 -->
<launch>
  <arg name="port" default="/dev/ttyUSB0"/>
  <arg name="baud" default="115200"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env PWD)/board.bag"/>
  <arg name="calibration" default="$(dirname)/../config/calibration.yaml"/>
  <!-- the web page on http://127.0.0.1:8080/ (launch/ground_station.launch) -->
  <arg name="ground_station" default="false"/>

  <node pkg="imu_board_driver" type="board_driver_node" name="imu_board_driver" output="screen" required="false">
    <rosparam command="load" file="$(dirname)/../config/board.yaml"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="calibration_file" value="$(arg calibration)"/>
  </node>

  <include file="$(dirname)/stack.launch"/>

  <include if="$(arg record)" file="$(dirname)/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>

  <include if="$(arg ground_station)" file="$(dirname)/ground_station.launch"/>
</launch>
