// The AHRS and the navigation filter as nodelets (README "Nodelets"): the same classes
// ahrs_node and navigation_node run, loaded into a nodelet manager beside the driver so
// that imu/data_raw, imu/mag, imu/data and tf pass as shared pointers in one process.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <string>

#include "imu_fusion/latency_probe.h"
#include "imu_fusion/ahrs_ros.h"
#include "imu_fusion/navigation_ros.h"

namespace imu_fusion {

// Single-threaded handles: each class expects its callbacks one at a time, as under the
// node's ros::spin() (the manager serves each nodelet's own queue on one thread at a time).
class AhrsNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { node_ = std::make_unique<AhrsRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<AhrsRos> node_;
};

class NavigationNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    node_ = std::make_unique<NavigationRos>(getNodeHandle(), getPrivateNodeHandle());
  }
  std::unique_ptr<NavigationRos> node_;
};

// The bench's latency probe in the manager: imu/data and tf as the stack's own
// nodelets receive them (scripts/bench_nodes.py --nodelets).
class LatencyProbeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    std::string error;
    if (!probe_.start(getNodeHandle(), getPrivateNodeHandle(), error)) NODELET_FATAL("%s", error.c_str());
  }
  LatencyProbe probe_;
};

}  // namespace imu_fusion

PLUGINLIB_EXPORT_CLASS(imu_fusion::AhrsNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(imu_fusion::NavigationNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(imu_fusion::LatencyProbeNodelet, nodelet::Nodelet)
