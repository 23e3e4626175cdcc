// The driver and static_frames as nodelets (README "Nodelets"): the same classes the
// board_driver_node and static_frames executables run, loaded into a nodelet manager so
// that the stack's 400 Hz topics pass between nodes as shared pointers in one process
// instead of through TCP and thread hand-offs.
#include <memory>
#include <string>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "imu_board_driver/board_driver_ros.h"
#include "imu_board_driver/static_frames.h"

namespace imu_board {

class BoardDriverNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    // Multi-threaded handles, as the node's AsyncSpinner(2): a ~gather call waits for
    // samples without blocking the diagnostics timer. The reader thread is the class's own.
    try {
      driver_ = std::make_unique<BoardDriverRos>(getMTNodeHandle(), getMTPrivateNodeHandle());
    } catch (const std::exception& e) {
      // The node exits with 1 here; a nodelet cannot end the manager, so it says so
      // and stays unloaded in effect (no port opened, nothing published).
      NODELET_FATAL("imu_board_driver: %s", e.what());
    }
  }
  std::unique_ptr<BoardDriverRos> driver_;
};

class StaticFramesNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    std::string error;
    if (!frames_.start(getPrivateNodeHandle(), error)) NODELET_FATAL("%s", error.c_str());
    else NODELET_INFO("static_frames: %zu transforms published", frames_.count());
  }
  StaticFrames frames_;
};

}  // namespace imu_board

PLUGINLIB_EXPORT_CLASS(imu_board::BoardDriverNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(imu_board::StaticFramesNodelet, nodelet::Nodelet)
