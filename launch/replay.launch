<!-- Reprocess a recorded bag through the estimator nodes with the bag's clock:
     roslaunch launch/replay.launch bag:=/path/flight.bag [rate:=1] [record:=true out:=replayed.bag]
     Only the driver's raw topics are played, so the estimates are computed afresh. -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="start_s" default="0"/>
  <arg name="record" default="false"/>
  <arg name="out" default="$(env PWD)/replayed.bag"/>
  <param name="use_sim_time" value="true"/>

  <node pkg="rosbag" type="play" name="player" required="true"
        args="--clock --quiet -d 1 -r $(arg rate) -s $(arg start_s) $(arg bag) --topics /imu/data_raw /imu/mag /pressure /temperature /gps/nmea_sentence /board/imu"/>

  <include file="$(dirname)/stack.launch"/>

  <include if="$(arg record)" file="$(dirname)/record.launch">
    <arg name="bag" value="$(arg out)"/>
  </include>
</launch>
