<!-- The estimator nodes and fixed frames, fed by the driver's topics (live, virtual or
     replayed). Included by board.launch, virtual_board.launch and replay.launch.
     Each node's parameters come from one YAML in config/ (documented there and in the
     package READMEs). -->
<launch>
  <arg name="gps" default="true"/>
  <arg name="altitude" default="true"/>
  <arg name="ahrs" default="true"/>
  <arg name="navigation" default="true"/>
  <!-- the AHRS publishes odom -> base_link only when no navigation node owns it -->
  <arg name="ahrs_tf" default="$(eval not arg('navigation'))"/>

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
</launch>
