<!-- gps_nmea_bridge_node with config/gps.yaml. port:=/dev/ttyUSB0 reads a GPS on its own
     serial port instead of the board driver's gps/nmea_sentence. -->
<launch>
  <arg name="config" default="$(dirname)/../../config/gps.yaml"/>
  <arg name="port" default=""/>
  <arg name="baud" default="9600"/>
  <node pkg="gps_nmea_bridge" type="gps_nmea_bridge_node" name="gps_nmea_bridge" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
  </node>
</launch>
