// imu_fusion/ahrs_node: orientation from imu/data_raw + imu/mag (README "AHRS node").
#include <ros/ros.h>

#include "imu_fusion/ahrs_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "ahrs");
  imu_fusion::AhrsRos node(ros::NodeHandle(), ros::NodeHandle("~"));
  ros::spin();
  return 0;
}
