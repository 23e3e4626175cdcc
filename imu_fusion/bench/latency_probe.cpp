#include "imu_fusion/latency_probe.h"

#include <algorithm>

namespace imu_fusion {

bool LatencyProbe::start(ros::NodeHandle nh, ros::NodeHandle pnh, std::string& error) {
  std::string path;
  if (!pnh.getParam("output", path) || path.empty()) {
    error = "latency_probe: ~output (file for the records) is required";
    return false;
  }
  out_ = std::fopen(path.c_str(), "w");
  if (!out_) {
    error = "latency_probe: cannot write " + path;
    return false;
  }
  pnh.param<std::string>("tf_child", tf_child_, tf_child_);
  double flush_period_s = 0.5;
  pnh.param("flush_period_s", flush_period_s, flush_period_s);
  pending_.reserve(4096);
  // tcpNoDelay: an external probe must not wait for Nagle (the stack's subscribers use it
  // on the 400 Hz topics too); in-process the hint has no effect.
  imu_sub_ = nh.subscribe("imu/data", 2000, &LatencyProbe::onImu, this, ros::TransportHints().tcpNoDelay());
  tf_sub_ = nh.subscribe("/tf", 2000, &LatencyProbe::onTf, this, ros::TransportHints().tcpNoDelay());
  flush_timer_ = nh.createWallTimer(ros::WallDuration(std::max(flush_period_s, 0.05)),
                                    [this](const ros::WallTimerEvent&) { flush(); });
  return true;
}

void LatencyProbe::startWhenConfigured(ros::NodeHandle nh, ros::NodeHandle pnh) {
  configured_timer_ = nh.createWallTimer(ros::WallDuration(0.5), [this, nh, pnh](const ros::WallTimerEvent&) {
    std::string path;
    if (!pnh.getParamCached("output", path) || path.empty()) return;
    configured_timer_.stop();
    std::string error;
    if (!start(nh, pnh, error)) ROS_ERROR("%s", error.c_str());
  });
}

LatencyProbe::~LatencyProbe() {
  flush();
  if (out_) std::fclose(out_);
}

void LatencyProbe::onImu(const sensor_msgs::Imu::ConstPtr& msg) {
  const double now_s = ros::Time::now().toSec();
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.push_back({'i', now_s, msg->header.stamp.toSec()});
}

void LatencyProbe::onTf(const tf2_msgs::TFMessage::ConstPtr& msg) {
  const double now_s = ros::Time::now().toSec();
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& t : msg->transforms) {
    const std::string& c = t.child_frame_id;
    if (c.size() >= tf_child_.size() && c.compare(c.size() - tf_child_.size(), tf_child_.size(), tf_child_) == 0)
      pending_.push_back({'t', now_s, t.header.stamp.toSec()});
  }
}

void LatencyProbe::flush() {
  std::vector<Record> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(pending_);
    pending_.reserve(4096);
  }
  if (!out_) return;
  for (const Record& r : batch) std::fprintf(out_, "%c %.6f %.6f\n", r.kind, r.receive_s, r.stamp_s);
  std::fflush(out_);
}

}  // namespace imu_fusion
