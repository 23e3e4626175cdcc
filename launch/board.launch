<!-- The stack on a live board: roslaunch launch/board.launch port:=/dev/ttyUSB0 [nodelets:=true] -->
<launch>
  <arg name="port" default="/dev/ttyUSB0"/>
  <arg name="baud" default="115200"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env PWD)/board.bag"/>
  <arg name="calibration" default="$(dirname)/../config/calibration.yaml"/>
  <!-- the web page on http://127.0.0.1:8080/ (launch/ground_station.launch) -->
  <arg name="ground_station" default="false"/>

  <!-- true: the driver and the estimators as nodelets in one manager (stack.launch, README
       "Performance"); the default comes from IMU_STACK_NODELETS (unset: false) -->
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <arg name="manager" default="imu_stack_manager"/>
  <!-- worker threads of the manager (nodelet's ~num_worker_threads) -->
  <arg name="manager_threads" default="4"/>

  <node unless="$(arg nodelets)" pkg="imu_board_driver" type="board_driver_node" name="imu_board_driver" output="screen" required="false">
    <rosparam command="load" file="$(dirname)/../config/board.yaml"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="calibration_file" value="$(arg calibration)"/>
  </node>

  <group if="$(arg nodelets)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
      <param name="num_worker_threads" value="$(arg manager_threads)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="imu_board_driver" output="screen"
          args="load imu_board_driver/BoardDriver $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/board.yaml"/>
      <param name="port" value="$(arg port)"/>
      <param name="baud" value="$(arg baud)"/>
      <param name="calibration_file" value="$(arg calibration)"/>
    </node>
  </group>

  <include file="$(dirname)/stack.launch">
    <arg name="nodelets" value="$(arg nodelets)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
  </include>

  <include if="$(arg record)" file="$(dirname)/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>

  <include if="$(arg ground_station)" file="$(dirname)/ground_station.launch"/>
</launch>
