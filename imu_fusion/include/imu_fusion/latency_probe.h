// LatencyProbe (scripts/bench_nodes.py, README "Performance"): how late imu/data and the
// tf to base_link reach a subscriber. Each message's receive time (ros::Time::now() in
// the callback) and header stamp go to ~output as text lines
//   i <receive_s> <stamp_s>      imu/data
//   t <receive_s> <stamp_s>      /tf, one line per transform whose child ends in ~tf_child
// flushed every ~flush_period_s (the script reads the file while the probe runs and keeps
// the lines inside its own measuring window). As the latency_probe executable it is an
// external subscriber (TCP, tcpNoDelay); loaded into the stack's nodelet manager
// (imu_fusion/LatencyProbe) it sees the messages as the stack's own nodelets do; in
// imu_stack (~latency_probe true) it is served with the estimators right after each
// publish, so its receive time is the publishing time.
#pragma once

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

namespace imu_fusion {

class LatencyProbe {
 public:
  // false with a message when ~output is missing or cannot be opened.
  bool start(ros::NodeHandle nh, ros::NodeHandle pnh, std::string& error);
  // start() once ~output is set (looked up every 0.5 s, cached): imu_stack creates the
  // probe with the stack, and the bench sets ~output when its measuring window begins, so
  // the window before it measures the stack without the probe's subscriptions.
  void startWhenConfigured(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~LatencyProbe();

 private:
  struct Record {
    char kind;
    double receive_s, stamp_s;
  };
  void onImu(const sensor_msgs::Imu::ConstPtr& msg);
  void onTf(const tf2_msgs::TFMessage::ConstPtr& msg);
  void flush();

  std::mutex mutex_;
  std::vector<Record> pending_;
  std::FILE* out_ = nullptr;
  std::string tf_child_ = "base_link";
  ros::Subscriber imu_sub_, tf_sub_;
  ros::WallTimer flush_timer_, configured_timer_;
};

}  // namespace imu_fusion
