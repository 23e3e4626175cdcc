<!-- The estimator nodes and fixed frames, fed by the driver's topics (live, virtual or
     replayed). Included by board.launch, virtual_board.launch and replay.launch. -->
<launch>
  <node pkg="imu_board_driver" type="static_frames" name="static_frames">
    <rosparam command="load" file="$(dirname)/../config/frames.yaml"/>
  </node>
</launch>
