<!-- The board's firmware under emulation, driven by the unchanged stack:
     roslaunch launch/emulated_board.launch
     QEMU (netduinoplus2) runs the firmware image with USART1 on the pseudo-terminal
     `port` and USART2 on a socket served by sensor_server (the four chips' registers
     fed by the virtual board's sensor models, hardware unit `unit`); then
     launch/board.launch port:=<that terminal>, unchanged. firmware/README.md. -->
<launch>
  <!-- pseudo-terminal of USART1 (a symlink, kept across QEMU restarts) -->
  <arg name="port" default="/tmp/imu_emulated_board"/>
  <!-- QEMU's USART2 socket, sensor_server's control FIFO, QEMU's pid file -->
  <arg name="sensor_socket" default="/tmp/imu_emulated_board_usart2.sock"/>
  <arg name="control" default="/tmp/imu_emulated_board_control"/>
  <arg name="pidfile" default="/tmp/imu_emulated_board_qemu.pid"/>
  <!-- every byte the firmware sent, for tests; empty: none -->
  <arg name="capture" default=""/>
  <!-- firmware image; empty: the devel space's, else build/firmware/emulated.elf -->
  <arg name="image" default=""/>
  <!-- virtual board hardware unit (fixed sensor errors) and noise seed of sensor_server -->
  <arg name="unit" default="1"/>
  <arg name="seed" default="1"/>
  <!-- unit 1's calibration, as for the virtual board -->
  <arg name="calibration" default="$(dirname)/../config/virtual_board_calibration.yaml"/>
  <arg name="baud" default="921600"/>

  <node pkg="imu_board_firmware" type="emulated_board.py" name="emulated_board" output="screen"
        args="--link $(arg port) --sensor-socket $(arg sensor_socket) --pidfile $(arg pidfile)
              --image=$(arg image) --capture=$(arg capture)"/>
  <node pkg="imu_board_firmware" type="sensor_server" name="sensor_server" output="screen"
        args="--socket $(arg sensor_socket) --control $(arg control) --unit $(arg unit) --seed $(arg seed)"/>

  <include file="$(dirname)/board.launch">
    <arg name="port" value="$(arg port)"/>
    <arg name="baud" value="$(arg baud)"/>
    <arg name="calibration" value="$(arg calibration)"/>
  </include>
</launch>
