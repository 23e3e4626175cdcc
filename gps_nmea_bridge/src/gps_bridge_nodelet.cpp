// gps_nmea_bridge as a nodelet (README "Nodelet"): the class gps_nmea_bridge_node runs,
// loaded into the stack's nodelet manager (launch/stack.launch nodelets:=true).
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "gps_nmea_bridge/gps_bridge_ros.h"

namespace gps_nmea {

class GpsBridgeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    // Single-threaded handles: the node's callbacks run on one thread too (its serial
    // reader, when ~port is set, is the class's own thread).
    nh_ = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    bridge_ = std::make_unique<GpsBridgeRos>(nh_, pnh_);
  }
  ros::NodeHandle nh_, pnh_;
  std::unique_ptr<GpsBridgeRos> bridge_;
};

}  // namespace gps_nmea

PLUGINLIB_EXPORT_CLASS(gps_nmea::GpsBridgeNodelet, nodelet::Nodelet)
