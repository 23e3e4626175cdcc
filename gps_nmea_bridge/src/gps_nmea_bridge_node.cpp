// gps_nmea_bridge_node: NMEA 0183 from the board driver (gps/nmea_sentence) or a serial
// port to gps/fix, gps/vel, gps/time_reference and diagnostics. See README.md.
#include <ros/ros.h>

#include "gps_nmea_bridge/gps_bridge_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "gps_nmea_bridge");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  gps_nmea::GpsBridgeRos bridge(nh, pnh);
  ros::AsyncSpinner spinner(1);  // callbacks on one thread; the serial reader has its own
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
