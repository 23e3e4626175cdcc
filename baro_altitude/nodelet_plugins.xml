<library path="lib/libbaro_altitude_nodelet">
  <class name="baro_altitude/BaroAltitude" type="baro_altitude::BaroAltitudeNodelet" base_class_type="nodelet::Nodelet">
    <description>baro_altitude_node as a nodelet: pressure, temperature, gps/fix (and imu/data) to altitude.</description>
  </class>
</library>
