<!-- rviz on the stack's estimate (config/view.rviz): tf axes of map/odom/base_link/imu_link,
     the fused odometry, the fused track as a Path, the GPS fixes and the AHRS orientation.
       roslaunch launch/view.launch                  next to a running stack or a replay
       roslaunch launch/view.launch rviz_args:=...   extra rviz options (e.g. fullscreen)
     scripts/view_track.py (started here as imu_stack_tests/view_track.py) turns what rviz
     cannot show by itself into displayable messages: odometry/filtered -> Path,
     gps/fix (NavSatFix) -> points in the map frame, imu/data -> a pose at the fused
     position. Its parameters are in its docstring. -->
<launch>
  <arg name="config" default="$(dirname)/../config/view.rviz"/>
  <arg name="rviz_args" default=""/>
  <!-- rviz closing ends the launch -->
  <arg name="required" default="true"/>

  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config) $(arg rviz_args)" required="$(arg required)"/>
  <node pkg="imu_stack_tests" type="view_track.py" name="view_track" output="screen">
    <param name="frame_id" value="map"/>
  </node>
</launch>
