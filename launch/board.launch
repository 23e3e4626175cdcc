<!-- The stack on a live board: roslaunch launch/board.launch port:=/dev/ttyUSB0 [nodelets:=true | single_process:=true] -->
<launch>
  <arg name="port" default="/dev/ttyUSB0"/>
  <arg name="baud" default="115200"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env PWD)/board.bag"/>
  <arg name="calibration" default="$(dirname)/../config/calibration.yaml"/>
  <!-- the web page on http://127.0.0.1:8080/ (launch/ground_station.launch) -->
  <arg name="ground_station" default="false"/>

  <!-- true: the driver and the estimators as nodelets in one manager (stack.launch,
       docs/performance.md); the default comes from IMU_STACK_NODELETS (unset: false) -->
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <arg name="manager" default="imu_stack_manager"/>
  <!-- worker threads of the manager (nodelet's ~num_worker_threads) -->
  <arg name="manager_threads" default="4"/>
  <!-- true: the driver and the estimators in one imu_stack process on the driver's reader
       thread (stack.launch); the default comes from IMU_STACK_SINGLE_PROCESS (unset: false) -->
  <arg name="single_process" default="$(optenv IMU_STACK_SINGLE_PROCESS false)"/>
  <!-- SCHED_FIFO priority of the driver's reader thread (~realtime_priority; 0: normal) -->
  <arg name="realtime_priority" default="0"/>
  <!-- single_process: the bench's latency probe inside imu_stack (scripts/bench_nodes.py) -->
  <arg name="latency_probe" default="false"/>
  <arg name="use_nodelets" value="$(eval arg('nodelets') and not arg('single_process'))"/>

  <!-- The driver's parameters, once for every mode, under its node name (in imu_stack too) -->
  <group ns="imu_board_driver">
    <rosparam command="load" file="$(dirname)/../config/board.yaml"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="calibration_file" value="$(arg calibration)"/>
    <param name="realtime_priority" value="$(arg realtime_priority)"/>
  </group>

  <node unless="$(eval arg('use_nodelets') or arg('single_process'))" pkg="imu_board_driver"
        type="board_driver_node" name="imu_board_driver" output="screen" required="false"/>

  <group if="$(arg use_nodelets)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen">
      <param name="num_worker_threads" value="$(arg manager_threads)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="imu_board_driver" output="screen"
          args="load imu_board_driver/BoardDriver $(arg manager)"/>
  </group>
  <!-- single_process: imu_stack (stack.launch, driver_in_process) runs the driver -->

  <include file="$(dirname)/stack.launch">
    <arg name="nodelets" value="$(arg nodelets)"/>
    <arg name="single_process" value="$(arg single_process)"/>
    <arg name="driver_in_process" value="$(arg single_process)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="start_manager" value="false"/>
    <arg name="latency_probe" value="$(arg latency_probe)"/>
  </include>

  <include if="$(arg record)" file="$(dirname)/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>

  <include if="$(arg ground_station)" file="$(dirname)/ground_station.launch"/>
</launch>
