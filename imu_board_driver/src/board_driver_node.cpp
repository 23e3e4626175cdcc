// imu_board_driver node: the board's serial frames -> imu/data_raw, imu/mag, pressure,
// temperature, gps/nmea_sentence, board/imu; commands through ~send_frame, ~gather,
// ~set_streaming. All parameters are documented in the package README.
#include <ros/ros.h>

#include "imu_board_driver/board_driver_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "imu_board_driver");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    imu_board::BoardDriverRos driver(nh, pnh);
    // Two threads: a gather call waits for samples without blocking diagnostics.
    ros::AsyncSpinner spinner(2);
    spinner.start();
    ros::waitForShutdown();
  } catch (const std::exception& e) {
    ROS_FATAL("imu_board_driver: %s", e.what());
    return 1;
  }
  return 0;
}
