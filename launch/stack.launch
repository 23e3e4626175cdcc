<!-- The estimator nodes and fixed frames, fed by the driver's topics (live, virtual or
     replayed). Included by board.launch, virtual_board.launch and replay.launch.
     Each node's parameters come from one YAML in config/ (documented there and in the
     package READMEs).
     nodelets:=true runs them as nodelets in one nodelet manager (docs/performance.md):
     the same node names, parameters, topics and services, but the 400 Hz messages pass
     between them as shared pointers in one process instead of through TCP. The default
     comes from the environment variable IMU_STACK_NODELETS (unset: false, separate
     processes), so that a whole launch tree (virtual_board.launch, the rostests) can be
     switched without an argument on every include.
     single_process:=true (or IMU_STACK_SINGLE_PROCESS=true) runs them in one imu_stack
     process on one thread, served right after each sample is published: with the driver
     (driver_in_process:=true, board.launch passes it) on the driver's reader thread. The
     same node names for parameters, services and diagnostics; it wins over nodelets. -->
<launch>
  <arg name="gps" default="true"/>
  <arg name="altitude" default="true"/>
  <arg name="ahrs" default="true"/>
  <arg name="navigation" default="true"/>
  <!-- the AHRS publishes odom -> base_link only when no navigation node owns it -->
  <arg name="ahrs_tf" default="$(eval not arg('navigation'))"/>
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <arg name="single_process" default="$(optenv IMU_STACK_SINGLE_PROCESS false)"/>
  <!-- single_process: the board driver runs in imu_stack too (its parameters in
       /imu_board_driver, loaded by board.launch); false: the raw topics come from elsewhere -->
  <arg name="driver_in_process" default="false"/>
  <arg name="use_nodelets" value="$(eval arg('nodelets') and not arg('single_process'))"/>
  <!-- the manager's node name; board.launch starts it (start_manager:=false here) so that
       the driver shares it -->
  <arg name="manager" default="imu_stack_manager"/>
  <arg name="start_manager" default="true"/>
  <!-- worker threads of the manager (nodelet's ~num_worker_threads) -->
  <arg name="manager_threads" default="4"/>
  <!-- single_process: the bench's latency probe inside imu_stack (scripts/bench_nodes.py) -->
  <arg name="latency_probe" default="false"/>

  <node if="$(eval arg('use_nodelets') and arg('start_manager'))" pkg="nodelet" type="nodelet"
        name="$(arg manager)" args="manager" output="screen">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>

  <!-- Parameters, once for every mode: each component reads its private parameters under
       the node name it has in all three (the node's, the `nodelet load` client's, or its
       namespace in imu_stack), from one YAML in config/. -->
  <rosparam ns="static_frames" command="load" file="$(dirname)/../config/frames.yaml"/>
  <rosparam if="$(arg gps)" ns="gps_nmea_bridge" command="load" file="$(dirname)/../config/gps.yaml"/>
  <rosparam if="$(arg altitude)" ns="baro_altitude" command="load" file="$(dirname)/../config/altitude.yaml"/>
  <group if="$(arg ahrs)" ns="ahrs">
    <rosparam command="load" file="$(dirname)/../config/fusion.yaml"/>
    <param name="publish_tf" value="$(arg ahrs_tf)"/>
  </group>
  <rosparam if="$(arg navigation)" ns="navigation" command="load" file="$(dirname)/../config/navigation.yaml"/>

  <!-- Separate processes -->
  <group unless="$(eval arg('use_nodelets') or arg('single_process'))">
    <node pkg="imu_board_driver" type="static_frames" name="static_frames"/>
    <node if="$(arg gps)" pkg="gps_nmea_bridge" type="gps_nmea_bridge_node" name="gps_nmea_bridge" output="screen"/>
    <node if="$(arg altitude)" pkg="baro_altitude" type="baro_altitude_node" name="baro_altitude" output="screen"/>
    <node if="$(arg ahrs)" pkg="imu_fusion" type="ahrs_node" name="ahrs" output="screen"/>
    <node if="$(arg navigation)" pkg="imu_fusion" type="navigation_node" name="navigation" output="screen"/>
  </group>

  <!-- The same in the manager (the nodelet's private namespace is its client's name). -->
  <group if="$(arg use_nodelets)">
    <node pkg="nodelet" type="nodelet" name="static_frames" args="load imu_board_driver/StaticFrames $(arg manager)"/>
    <node if="$(arg gps)" pkg="nodelet" type="nodelet" name="gps_nmea_bridge" output="screen"
          args="load gps_nmea_bridge/GpsBridge $(arg manager)"/>
    <node if="$(arg altitude)" pkg="nodelet" type="nodelet" name="baro_altitude" output="screen"
          args="load baro_altitude/BaroAltitude $(arg manager)"/>
    <node if="$(arg ahrs)" pkg="nodelet" type="nodelet" name="ahrs" output="screen"
          args="load imu_fusion/Ahrs $(arg manager)"/>
    <node if="$(arg navigation)" pkg="nodelet" type="nodelet" name="navigation" output="screen"
          args="load imu_fusion/Navigation $(arg manager)"/>
  </group>

  <!-- One process, one thread. -->
  <node if="$(eval arg('single_process') and not arg('use_nodelets'))" pkg="imu_stack" type="imu_stack"
        name="imu_stack" output="screen">
    <param name="driver" value="$(arg driver_in_process)"/>
    <param name="gps" value="$(arg gps)"/>
    <param name="altitude" value="$(arg altitude)"/>
    <param name="ahrs" value="$(arg ahrs)"/>
    <param name="navigation" value="$(arg navigation)"/>
    <param name="latency_probe" value="$(arg latency_probe)"/>
  </node>
</launch>
