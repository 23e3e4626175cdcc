<!-- The ground station: the stack's state as a web page on http://<bind>:<port>/
     roslaunch launch/ground_station.launch [port:=8080] [bind:=127.0.0.1] [allow_commands:=false] [allow_record:=false]
     Also included by board.launch / virtual_board.launch with ground_station:=true.
     Safe by default: local only, commands to the board and recording refused; bound beyond
     loopback, every request needs the token printed at start. See ground_station/README.md. -->
<launch>
  <arg name="port" default="8080"/>
  <arg name="bind" default="127.0.0.1"/>
  <arg name="allow_commands" default="false"/>
  <!-- rosbag record on this machine from the page (bounded: config/ground_station.yaml) -->
  <arg name="allow_record" default="false"/>
  <!-- empty: only the page's own origins (http://localhost:<port>, http://127.0.0.1:<port>, http://<bind>:<port>) -->
  <arg name="allowed_origins" default=""/>
  <!-- the node name on the driver's /rosout lines; empty: what the driver says in <driver_ns>/log_node_name -->
  <arg name="driver_log_name" default=""/>

  <node pkg="ground_station" type="ground_station_node" name="ground_station" output="screen" required="false">
    <rosparam command="load" file="$(dirname)/../config/ground_station.yaml"/>
    <param name="port" value="$(arg port)"/>
    <param name="bind_address" value="$(arg bind)"/>
    <param name="allow_commands" value="$(arg allow_commands)"/>
    <param name="allow_record" value="$(arg allow_record)"/>
    <param name="allowed_origins" value="$(arg allowed_origins)"/>
    <param name="driver_log_name" value="$(arg driver_log_name)"/>
  </node>
</launch>
