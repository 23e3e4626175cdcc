<library path="lib/libimu_board_driver_nodelets">
  <class name="imu_board_driver/BoardDriver" type="imu_board::BoardDriverNodelet" base_class_type="nodelet::Nodelet">
    <description>The board driver (board_driver_node) as a nodelet: serial frames to imu/data_raw, imu/mag, pressure, temperature, gps/nmea_sentence; the ~send_frame, ~gather and ~set_streaming services.</description>
  </class>
  <class name="imu_board_driver/StaticFrames" type="imu_board::StaticFramesNodelet" base_class_type="nodelet::Nodelet">
    <description>static_frames as a nodelet: the ~transforms list on /tf_static.</description>
  </class>
</library>
