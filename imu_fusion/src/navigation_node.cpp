// navigation_node: INS/GPS/baro/magnetometer navigation (imu_fusion::navigation) as a
// ROS node. Topics, parameters and frames: imu_fusion/README.md, "Navigation".
#include "imu_fusion/navigation_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "navigation_node");
  imu_fusion::NavigationRos node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  return 0;
}
