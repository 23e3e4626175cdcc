// static_frames: publishes the board's fixed mounting transforms (base_link -> imu_link,
// base_link -> gps, ...) once, latched, from the ~transforms parameter (config/frames.yaml).
// Debian's ROS lacks tf2_ros's static_transform_publisher executable; this node does that
// job from a YAML list so that mounting lives in config/ beside the rest. The work is in
// static_frames.cpp, shared with the nodelet (board_driver_nodelet.cpp).
//
// ~transforms: list of {parent, child, xyz: [x, y, z] (m), rpy: [roll, pitch, yaw] (rad)}
#include <string>

#include <ros/ros.h>

#include "imu_board_driver/static_frames.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "static_frames");
  imu_board::StaticFrames frames;
  std::string error;
  if (!frames.start(ros::NodeHandle("~"), error)) {
    ROS_FATAL("%s", error.c_str());
    return 1;
  }
  ROS_INFO("static_frames: %zu transforms published", frames.count());
  ros::spin();
  return 0;
}
