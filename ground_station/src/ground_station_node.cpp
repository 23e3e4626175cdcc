// ground_station_node: serves the ground station page and streams the stack's state to
// it (README). The work is in GroundStationRos and the ROS-free core.
#include <ros/ros.h>

#include "ground_station_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "ground_station");
  ros::NodeHandle nh, pnh("~");
  ground_station::GroundStationRos gs(nh, pnh);
  if (!gs.start()) return 1;
  ros::spin();
  gs.stop();
  return 0;
}
