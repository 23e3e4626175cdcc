<library path="lib/libimu_fusion_nodelets">
  <class name="imu_fusion/Ahrs" type="imu_fusion::AhrsNodelet" base_class_type="nodelet::Nodelet">
    <description>The AHRS (ahrs_node) as a nodelet: imu/data_raw + imu/mag to imu/data, imu/rpy and tf.</description>
  </class>
  <class name="imu_fusion/Navigation" type="imu_fusion::NavigationNodelet" base_class_type="nodelet::Nodelet">
    <description>The INS/GPS/baro navigation filter (navigation_node) as a nodelet.</description>
  </class>
  <class name="imu_fusion/LatencyProbe" type="imu_fusion::LatencyProbeNodelet" base_class_type="nodelet::Nodelet">
    <description>Bench tool: receive time minus header stamp of imu/data and tf to base_link, written to ~output (scripts/bench_nodes.py).</description>
  </class>
</library>
