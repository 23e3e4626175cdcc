<!-- Reprocess a recorded bag through the estimator nodes with the bag's clock:
     roslaunch launch/replay.launch bag:=/path/flight.bag [rate:=1] [record:=true out:=replayed.bag] [site:=site.yaml] [params:=mine.yaml]
     Only the driver's raw topics are played, so the estimates are computed afresh.
     site: a YAML loaded over the config/ defaults, as the live run had it (a bag of the
     virtual board: site:=config/virtual_board_site.yaml). -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="start_s" default="0"/>
  <arg name="record" default="false"/>
  <arg name="out" default="$(env PWD)/replayed.bag"/>
  <arg name="site" default=""/>
  <!-- a second YAML over that (e.g. a configuration of your own for this replay) -->
  <arg name="params" default=""/>
  <!-- s between the start and the first message played: time for the nodes to subscribe -->
  <arg name="delay_s" default="1"/>
  <!-- true: start paused (rosservice call /player/pause_playback false to go), e.g. until
       every node and a recorder have subscribed on a loaded machine -->
  <arg name="pause" default="false"/>
  <!-- how the estimators run (stack.launch): nodelets:=true in a nodelet manager,
       single_process:=true in one imu_stack process -->
  <arg name="nodelets" default="$(optenv IMU_STACK_NODELETS false)"/>
  <arg name="single_process" default="$(optenv IMU_STACK_SINGLE_PROCESS false)"/>
  <arg name="pause_flag" value="$(eval '--pause' if arg('pause') else '')"/>
  <param name="use_sim_time" value="true"/>

  <node pkg="rosbag" type="play" name="player" required="true"
        args="--clock --quiet $(arg pause_flag) -d $(arg delay_s) -r $(arg rate) -s $(arg start_s) $(arg bag) --topics /imu/data_raw /imu/mag /pressure /temperature /gps/nmea_sentence /board/imu"/>

  <include file="$(dirname)/stack.launch">
    <arg name="nodelets" value="$(arg nodelets)"/>
    <arg name="single_process" value="$(arg single_process)"/>
  </include>

  <include if="$(arg record)" file="$(dirname)/record.launch">
    <arg name="bag" value="$(arg out)"/>
  </include>

  <!-- after the includes, so that it wins over config/ as in virtual_board.launch -->
  <rosparam if="$(eval site != '')" command="load" file="$(arg site)"/>
  <rosparam if="$(eval params != '')" command="load" file="$(arg params)"/>
</launch>
