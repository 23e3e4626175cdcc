// baro_altitude_node: barometer + GPS (+ IMU) altitude. See README.md.
#include <ros/ros.h>

#include "baro_altitude/baro_altitude_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "baro_altitude");
  ros::NodeHandle nh, pnh("~");
  baro_altitude::NodeParams params;
  std::string error;
  if (!baro_altitude::loadParams(pnh, params, error)) {
    ROS_FATAL("baro_altitude: %s", error.c_str());
    return 1;
  }
  baro_altitude::BaroAltitudeRos node(nh, pnh, params);
  ros::spin();
  return 0;
}
