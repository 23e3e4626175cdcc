# dynamic_reconfigure configs of imu_fusion. Included from CMakeLists.txt BEFORE
# catkin_package(), as generate_dynamic_reconfigure_options requires. Nodes that use a
# config add_dependencies(<target> ${PROJECT_NAME}_gencfg).
generate_dynamic_reconfigure_options(
  cfg/Orientation.cfg
  cfg/Navigation.cfg)
