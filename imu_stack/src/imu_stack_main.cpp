// imu_stack: the board driver and every estimator in one process, on one thread
// (README "Performance", launch single_process:=true).
//
// Separate nodes pass each 400 Hz sample through TCP and several thread hand-offs; a
// nodelet manager still hands it from the driver's reader thread to a worker thread per
// subscriber. Here the estimators' subscriptions, timers and services share one callback
// queue that the driver's reader thread serves right after it publishes (the driver's
// after_read hook): a sample is read, decoded, published, fused and published again
// without waking another thread. Topics, services, parameters and diagnostics are the
// separate nodes': each component keeps the node's name as its private namespace
// (/imu_board_driver, /ahrs, ...), so that tools, tests and config/ see no difference.
//
// Parameters (private):
//   ~driver (bool, true)          the board driver in this process (false: the raw topics
//                                 come from elsewhere, e.g. a bag; the main thread then
//                                 serves the estimators)
//   ~static_frames, ~gps, ~altitude, ~ahrs, ~navigation (bool, true)  which components run
//   ~latency_probe (bool, false)  the bench's latency probe in the process, served with the
//                                 estimators (scripts/bench_nodes.py); it records once
//                                 /latency_probe_in_process/output is set
//
// The trade-off against separate processes: one fault stops all, the raw data included.
#include <memory>
#include <string>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include "imu_fusion/latency_probe.h"
#include "imu_fusion/ahrs_ros.h"
#include "baro_altitude/baro_altitude_ros.h"
#include "gps_nmea_bridge/gps_bridge_ros.h"
#include "imu_board_driver/board_driver_ros.h"
#include "imu_board_driver/static_frames.h"
#include "imu_fusion/navigation_ros.h"

namespace {

// A callback can publish to a component of this process (the AHRS's imu/data to the
// navigation filter): that message joins the queue during the call, so serve until the
// queue is empty. The bound only guards against components feeding each other forever.
void serveUntilEmpty(ros::CallbackQueue& queue) {
  for (int pass = 0; pass < 8 && !queue.isEmpty(); ++pass) queue.callAvailable();
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "imu_stack");
  ros::NodeHandle pnh("~");
  bool with_driver = true, with_frames = true, with_gps = true, with_altitude = true,
       with_ahrs = true, with_navigation = true, with_probe = false;
  pnh.param("driver", with_driver, with_driver);
  pnh.param("static_frames", with_frames, with_frames);
  pnh.param("gps", with_gps, with_gps);
  pnh.param("altitude", with_altitude, with_altitude);
  pnh.param("ahrs", with_ahrs, with_ahrs);
  pnh.param("navigation", with_navigation, with_navigation);
  pnh.param("latency_probe", with_probe, with_probe);

  // Every estimator's handles use this queue; the driver's own (services, diagnostics,
  // ~gather waiting for samples) stay on the global queue and its spinner threads.
  ros::CallbackQueue estimators_queue;
  auto handle = [&estimators_queue](const std::string& ns) {
    ros::NodeHandle h(ns);
    h.setCallbackQueue(&estimators_queue);
    return h;
  };
  ros::NodeHandle nh = handle("");

  // Declared in data-flow order: destroyed in reverse, the driver (declared last) stops
  // its reader thread first, before the estimators it feeds go away.
  imu_board::StaticFrames frames;
  std::unique_ptr<gps_nmea::GpsBridgeRos> gps;
  std::unique_ptr<baro_altitude::BaroAltitudeRos> altitude;
  std::unique_ptr<imu_fusion::AhrsRos> ahrs;
  std::unique_ptr<imu_fusion::NavigationRos> navigation;
  std::unique_ptr<imu_fusion::LatencyProbe> probe;
  std::unique_ptr<imu_board::BoardDriverRos> driver;
  try {
    if (with_frames) {
      std::string error;
      if (!frames.start(handle("static_frames"), error)) {
        ROS_FATAL("imu_stack: static_frames: %s", error.c_str());
        return 1;
      }
    }
    if (with_gps) {
      ros::NodeHandle gps_pnh = handle("gps_nmea_bridge");
      gps = std::make_unique<gps_nmea::GpsBridgeRos>(nh, gps_pnh);
    }
    if (with_altitude) {
      ros::NodeHandle altitude_pnh = handle("baro_altitude");
      baro_altitude::NodeParams params;
      std::string error;
      if (!baro_altitude::loadParams(altitude_pnh, params, error)) {
        ROS_FATAL("imu_stack: baro_altitude: %s", error.c_str());
        return 1;
      }
      altitude = std::make_unique<baro_altitude::BaroAltitudeRos>(nh, altitude_pnh, params);
    }
    if (with_ahrs) ahrs = std::make_unique<imu_fusion::AhrsRos>(nh, handle("ahrs"));
    if (with_navigation) navigation = std::make_unique<imu_fusion::NavigationRos>(nh, handle("navigation"));
    if (with_probe) {
      probe = std::make_unique<imu_fusion::LatencyProbe>();
      probe->startWhenConfigured(nh, handle("latency_probe_in_process"));
    }

    if (with_driver) {
      driver = std::make_unique<imu_board::BoardDriverRos>(
          ros::NodeHandle(), ros::NodeHandle("imu_board_driver"),
          [&estimators_queue] { serveUntilEmpty(estimators_queue); });
      ROS_INFO("imu_stack: driver and estimators on the driver's reader thread");
      // As board_driver_node: two threads, so that a ~gather call waiting for samples
      // does not block the driver's diagnostics.
      ros::AsyncSpinner spinner(2);
      spinner.start();
      ros::waitForShutdown();
    } else {
      ROS_INFO("imu_stack: estimators only (no driver), on the main thread");
      while (ros::ok()) estimators_queue.callAvailable(ros::WallDuration(0.1));
    }
  } catch (const std::exception& e) {
    ROS_FATAL("imu_stack: %s", e.what());
    return 1;
  }
  return 0;
}
