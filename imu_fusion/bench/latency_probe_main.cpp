// latency_probe: the LatencyProbe (latency_probe.h) as a process of its own, i.e. an
// external subscriber of imu/data and /tf. rosrun imu_fusion latency_probe _output:=FILE
#include <string>

#include <ros/ros.h>

#include "imu_fusion/latency_probe.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "latency_probe");
  imu_fusion::LatencyProbe probe;
  std::string error;
  if (!probe.start(ros::NodeHandle(), ros::NodeHandle("~"), error)) {
    ROS_FATAL("%s", error.c_str());
    return 1;
  }
  ros::spin();
  return 0;
}
