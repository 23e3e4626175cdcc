<!-- The stack on the virtual board (a simulated RC-aircraft flight on a pseudo-terminal):
     roslaunch launch/virtual_board.launch [duration_s:=150] [record:=true bag:=...] -->
<launch>
  <arg name="port" default="/tmp/imu_board_virtual"/>
  <arg name="duration_s" default="150"/>
  <!-- seed: the run's randomness (noise, gyro bias walk, GPS, faults); unit: the board's
       own sensor errors. config/virtual_board_calibration.yaml is unit 1's; another unit
       needs its own calibration:= file (virtual_board_capture print-truth-calibration unit=N) -->
  <arg name="seed" default="1"/>
  <arg name="unit" default="1"/>
  <!-- hidden:=true: the unit and seed also draw what a real board hides (misalignment,
       temperature drifts, mounting, site, weather, correlated GPS errors, latency);
       then give the calibration the tools made (imu_fusion/scripts/calibrate_session)
       and a site:= file of what a user knows (virtual_board ~site_yaml) -->
  <arg name="hidden" default="false"/>
  <!-- speed > 1 with publish_clock:=true runs the whole stack on the board's clock
       (use_sim_time), faster than real time -->
  <arg name="speed" default="1"/>
  <arg name="publish_clock" default="false"/>
  <arg name="loop" default="false"/>
  <!-- board_estimate_hz > 0: streamed frames also carry the board's own estimate (its
       truth as cooked fields), published by the driver on board/* -->
  <arg name="board_estimate_hz" default="0"/>
  <arg name="truth_csv" default=""/>
  <arg name="record" default="false"/>
  <!-- the virtual board's sensor errors as its calibration would find them -->
  <arg name="calibration" default="$(dirname)/../config/virtual_board_calibration.yaml"/>
  <!-- site and barometer parameters over config/ ("" for none): the default is unit 1's
       field as the simulation knows it -->
  <arg name="site" default="$(dirname)/../config/virtual_board_site.yaml"/>
  <arg name="bag" default="$(env PWD)/virtual_board.bag"/>
  <!-- the flight ends the launch unless it loops -->
  <arg name="required" default="true"/>
  <!-- the web page on http://127.0.0.1:8080/ (launch/ground_station.launch) -->
  <arg name="ground_station" default="false"/>
  <!-- how the stack runs (board.launch, docs/performance.md): separate processes by
       default, nodelets:=true in one nodelet manager, single_process:=true in imu_stack -->
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <arg name="single_process" default="$(optenv IMU_STACK_SINGLE_PROCESS false)"/>

  <param if="$(arg publish_clock)" name="use_sim_time" value="true"/>
  <node pkg="imu_board_driver" type="virtual_board" name="virtual_board" output="screen" required="$(arg required)">
    <param name="port" value="$(arg port)"/>
    <param name="duration_s" value="$(arg duration_s)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="unit" value="$(arg unit)"/>
    <param name="hidden" value="$(arg hidden)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="cooked_rate_hz" value="$(arg board_estimate_hz)"/>
    <param name="truth_csv" value="$(arg truth_csv)"/>
    <!-- exit when the flight is over, which ends the launch (required) -->
    <param name="exit_at_end" value="$(arg required)"/>
  </node>

  <include file="$(dirname)/board.launch">
    <arg name="port" value="$(arg port)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="calibration" value="$(arg calibration)"/>
    <arg name="ground_station" value="$(arg ground_station)"/>
    <arg name="nodelets" value="$(arg nodelets)"/>
    <arg name="single_process" value="$(arg single_process)"/>
  </include>

  <!-- The site file over config/ (after the includes, so that it wins). -->
  <rosparam if="$(eval site != '')" command="load" file="$(arg site)"/>
</launch>
