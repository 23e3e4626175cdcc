// static_frames: the board's fixed mounting transforms (base_link -> imu_link,
// base_link -> gps, ...) from the ~transforms parameter (config/frames.yaml), published
// once, latched, on /tf_static. Shared by the static_frames executable and nodelet.
//
// ~transforms: list of {parent, child, xyz: [x, y, z] (m), rpy: [roll, pitch, yaw] (rad)}
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

namespace imu_board {

class StaticFrames {
 public:
  // Reads ~transforms from pnh and publishes them; false with a message on a bad list.
  bool start(ros::NodeHandle pnh, std::string& error);
  std::size_t count() const { return count_; }

 private:
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> broadcaster_;
  std::size_t count_ = 0;
};

}  // namespace imu_board
