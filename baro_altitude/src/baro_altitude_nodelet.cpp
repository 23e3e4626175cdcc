// baro_altitude as a nodelet (README "Nodelet"): the class baro_altitude_node runs,
// loaded into the stack's nodelet manager (launch/stack.launch nodelets:=true).
#include <memory>
#include <string>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "baro_altitude/baro_altitude_ros.h"

namespace baro_altitude {

class BaroAltitudeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    NodeParams params;
    std::string error;
    if (!loadParams(getPrivateNodeHandle(), params, error)) {
      // The node exits with 1 here; a nodelet cannot end the manager: it stays idle.
      NODELET_FATAL("baro_altitude: %s", error.c_str());
      return;
    }
    node_ = std::make_unique<BaroAltitudeRos>(getNodeHandle(), getPrivateNodeHandle(), params);
  }
  std::unique_ptr<BaroAltitudeRos> node_;
};

}  // namespace baro_altitude

PLUGINLIB_EXPORT_CLASS(baro_altitude::BaroAltitudeNodelet, nodelet::Nodelet)
