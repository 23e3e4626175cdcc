<library path="lib/libgps_nmea_bridge_nodelet">
  <class name="gps_nmea_bridge/GpsBridge" type="gps_nmea::GpsBridgeNodelet" base_class_type="nodelet::Nodelet">
    <description>gps_nmea_bridge_node as a nodelet: gps/nmea_sentence (or a serial GPS) to gps/fix, gps/vel, gps/time_reference.</description>
  </class>
</library>
