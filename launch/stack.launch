<!-- The estimator nodes and fixed frames, fed by the driver's topics (live, virtual or
     replayed). Included by board.launch, virtual_board.launch and replay.launch.
     Each node's parameters come from one YAML in config/ (documented there and in the
     package READMEs).
     nodelets:=true runs them as nodelets in one nodelet manager (README "Performance"):
     the same node names, parameters, topics and services, but the 400 Hz messages pass
     between them as shared pointers in one process instead of through TCP. The default
     comes from the environment variable IMU_STACK_NODELETS (unset: false, separate
     processes), so that a whole launch tree (virtual_board.launch, the rostests) can be
     switched without an argument on every include. -->
<launch>
  <arg name="gps" default="true"/>
  <arg name="altitude" default="true"/>
  <arg name="ahrs" default="true"/>
  <arg name="navigation" default="true"/>
  <!-- the AHRS publishes odom -> base_link only when no navigation node owns it -->
  <arg name="ahrs_tf" default="$(eval not arg('navigation'))"/>
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <!-- the manager's node name; board.launch starts it (start_manager:=false here) so that
       the driver shares it -->
  <arg name="manager" default="imu_stack_manager"/>
  <arg name="start_manager" default="true"/>
  <!-- worker threads of the manager (nodelet's ~num_worker_threads) -->
  <arg name="manager_threads" default="4"/>

  <node if="$(eval arg('nodelets') and arg('start_manager'))" pkg="nodelet" type="nodelet"
        name="$(arg manager)" args="manager" output="screen">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>

  <!-- Separate processes -->
  <group unless="$(arg nodelets)">
    <node pkg="imu_board_driver" type="static_frames" name="static_frames">
      <rosparam command="load" file="$(dirname)/../config/frames.yaml"/>
    </node>

    <node if="$(arg gps)" pkg="gps_nmea_bridge" type="gps_nmea_bridge_node" name="gps_nmea_bridge" output="screen">
      <rosparam command="load" file="$(dirname)/../config/gps.yaml"/>
    </node>

    <node if="$(arg altitude)" pkg="baro_altitude" type="baro_altitude_node" name="baro_altitude" output="screen">
      <rosparam command="load" file="$(dirname)/../config/altitude.yaml"/>
    </node>
    <node if="$(arg ahrs)" pkg="imu_fusion" type="ahrs_node" name="ahrs" output="screen">
      <rosparam command="load" file="$(dirname)/../config/fusion.yaml"/>
      <param name="publish_tf" value="$(arg ahrs_tf)"/>
    </node>

    <node if="$(arg navigation)" pkg="imu_fusion" type="navigation_node" name="navigation" output="screen">
      <rosparam command="load" file="$(dirname)/../config/navigation.yaml"/>
    </node>
  </group>

  <!-- The same in the manager: each `nodelet load` client carries the node's name and
       private parameters (the nodelet's private namespace is the client's name). -->
  <group if="$(arg nodelets)">
    <node pkg="nodelet" type="nodelet" name="static_frames" args="load imu_board_driver/StaticFrames $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/frames.yaml"/>
    </node>

    <node if="$(arg gps)" pkg="nodelet" type="nodelet" name="gps_nmea_bridge" output="screen"
          args="load gps_nmea_bridge/GpsBridge $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/gps.yaml"/>
    </node>

    <node if="$(arg altitude)" pkg="nodelet" type="nodelet" name="baro_altitude" output="screen"
          args="load baro_altitude/BaroAltitude $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/altitude.yaml"/>
    </node>
    <node if="$(arg ahrs)" pkg="nodelet" type="nodelet" name="ahrs" output="screen"
          args="load imu_fusion/Ahrs $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/fusion.yaml"/>
      <param name="publish_tf" value="$(arg ahrs_tf)"/>
    </node>

    <node if="$(arg navigation)" pkg="nodelet" type="nodelet" name="navigation" output="screen"
          args="load imu_fusion/Navigation $(arg manager)">
      <rosparam command="load" file="$(dirname)/../config/navigation.yaml"/>
    </node>
  </group>
</launch>
