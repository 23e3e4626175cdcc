// virtual_board: the simulated board (or the replay of a recording) on a pseudo-terminal,
// as a ROS node so that launch files can start it and the truth is on topics. All the
// work is in the ROS-free imu_board::sim core; this file reads the parameters, reads a
// bag for replay, and publishes the truth and the frame counts.
#include <ros/ros.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/NavSatFix.h>
#include <std_msgs/UInt64.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "imu_board_driver/sim/bag_recording.h"
#include "imu_board_driver/sim/sim_options.h"
#include "imu_board_driver/sim/truth_csv.h"

using namespace imu_board::sim;

namespace {

bool paramToText(const XmlRpc::XmlRpcValue& v, std::string& out) {
  std::ostringstream o;
  o.precision(17);
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: out = static_cast<bool>(const_cast<XmlRpc::XmlRpcValue&>(v)) ? "true" : "false"; return true;
    case XmlRpc::XmlRpcValue::TypeInt: o << static_cast<int>(const_cast<XmlRpc::XmlRpcValue&>(v)); out = o.str(); return true;
    case XmlRpc::XmlRpcValue::TypeDouble: o << static_cast<double>(const_cast<XmlRpc::XmlRpcValue&>(v)); out = o.str(); return true;
    case XmlRpc::XmlRpcValue::TypeString: out = static_cast<std::string>(const_cast<XmlRpc::XmlRpcValue&>(v)); return true;
    case XmlRpc::XmlRpcValue::TypeArray: {  // a list of fault specs
      XmlRpc::XmlRpcValue& a = const_cast<XmlRpc::XmlRpcValue&>(v);
      for (int i = 0; i < a.size(); ++i) {
        std::string item;
        if (!paramToText(a[i], item)) return false;
        out += (i ? "," : "") + item;
      }
      return true;
    }
    default: return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "virtual_board");
  // SIGTERM (timeout, kill) ends the run like SIGINT: the pty and its symlink are removed.
  std::signal(SIGTERM, [](int) { ros::requestShutdown(); });
  ros::NodeHandle nh, pnh("~");

  VirtualBoardOptions opt;
  for (const auto& info : VirtualBoardOptions::table()) {
    XmlRpc::XmlRpcValue v;
    if (!pnh.getParam(info.name, v)) continue;
    std::string text, error;
    if (!paramToText(v, text) || !opt.set(info.name, text, error)) {
      ROS_FATAL("virtual_board: parameter ~%s: %s", info.name, error.empty() ? "unsupported type" : error.c_str());
      return 1;
    }
  }
  std::string error;
  if (!opt.validate(error)) {
    ROS_FATAL("virtual_board: %s", error.c_str());
    return 1;
  }

  ros::Publisher truth_pub = nh.advertise<nav_msgs::Odometry>("virtual_board/truth", 100);
  ros::Publisher fix_pub = nh.advertise<sensor_msgs::NavSatFix>("virtual_board/truth_fix", 20);
  ros::Publisher sent_pub = nh.advertise<std_msgs::UInt64>("virtual_board/frames_sent", 2, true);
  ros::Publisher data_sent_pub = nh.advertise<std_msgs::UInt64>("virtual_board/data_frames_sent", 2, true);
  // With ~publish_clock the board's time is the ROS time of the whole stack (use_sim_time):
  // /clock = the wall time at start + board time, so ~speed > 1 runs everything faster.
  ros::Publisher clock_pub;
  if (opt.publish_clock) clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  const ros::WallTime wall_start = ros::WallTime::now();
  const ros::Time clock_base(wall_start.sec, wall_start.nsec);

  std::unique_ptr<BoardEngine> board;
  SimulatedBoard* sim_board = nullptr;
  TruthCsvWriter csv;
  std::vector<nav_msgs::Odometry> pending_odom;
  std::vector<sensor_msgs::NavSatFix> pending_fix;
  pending_odom.reserve(64);
  pending_fix.reserve(16);

  try {
    if (!opt.replay_bag.empty()) {
      std::vector<RecordedSample> recording;
      if (!readBagRecording(opt.replay_bag, opt.replay_imu_topic, opt.replay_mag_topic, recording, error)) {
        ROS_FATAL("virtual_board: %s", error.c_str());
        return 1;
      }
      std::vector<ReplayCounts> counts;
      size_t bad = 0;
      if (!convertRecording(recording, opt.replay_scales, counts, bad)) {
        ROS_FATAL("virtual_board: bag sample %zu is not finite or goes back in time", bad);
        return 1;
      }
      ReplayConfig rc;
      rc.line = opt.sim.line;
      rc.loop = opt.sim.loop;
      rc.lead_in_s = opt.replay_lead_in_s;
      ROS_INFO("virtual_board: replaying %zu samples (%.1f s) of %s", counts.size(), counts.back().t_s,
               opt.replay_bag.c_str());
      board.reset(new ReplayBoard(rc, std::move(counts)));
    } else {
      sim_board = new SimulatedBoard(opt.sim);
      board.reset(sim_board);
    }
  } catch (const std::exception& e) {
    ROS_FATAL("virtual_board: %s", e.what());
    return 1;
  }

  if (sim_board) {
    if (opt.print_truth_calibration) {
      sim_board->writeTruthYaml(std::cout);
      std::cout << std::endl;
    }
    if (!opt.truth_calibration_yaml.empty()) {
      std::ofstream f(opt.truth_calibration_yaml);
      sim_board->writeTruthYaml(f);
      if (!f) ROS_ERROR("virtual_board: cannot write %s", opt.truth_calibration_yaml.c_str());
    }
    if (!opt.site_yaml.empty()) {
      std::ofstream f(opt.site_yaml);
      sim_board->writeSiteYaml(f);
      if (!f) ROS_ERROR("virtual_board: cannot write %s", opt.site_yaml.c_str());
    }
    if (!opt.truth_csv.empty() && !csv.open(opt.truth_csv, opt.truth_csv_every_n, error)) {
      ROS_FATAL("virtual_board: %s", error.c_str());
      return 1;
    }
    const double rate = opt.sim.imu_rate_hz;
    const uint64_t odom_every = opt.truth_rate_hz > 0 ? std::max<uint64_t>(1, std::llround(rate / opt.truth_rate_hz)) : 0;
    const uint64_t fix_every = opt.truth_fix_rate_hz > 0 ? std::max<uint64_t>(1, std::llround(rate / opt.truth_fix_rate_hz)) : 0;
    uint64_t sample = 0;
    sim_board->setTruthCallback([&, odom_every, fix_every](const TruthSample& s) {
      csv.write(s);
      if (odom_every && sample % odom_every == 0) {
        nav_msgs::Odometry o;
        o.header.stamp = clock_base + ros::Duration(s.t_board_s);  // kept with ~publish_clock
        o.header.frame_id = "map";
        o.child_frame_id = "base_link";
        const VehicleState& v = s.state;
        o.pose.pose.position.x = v.position_enu_m.x();
        o.pose.pose.position.y = v.position_enu_m.y();
        o.pose.pose.position.z = v.position_enu_m.z();
        o.pose.pose.orientation.w = v.q_body_to_enu.w();
        o.pose.pose.orientation.x = v.q_body_to_enu.x();
        o.pose.pose.orientation.y = v.q_body_to_enu.y();
        o.pose.pose.orientation.z = v.q_body_to_enu.z();
        Eigen::Vector3d vb = v.q_body_to_enu.conjugate() * v.velocity_enu_mps;  // twist in base_link
        o.twist.twist.linear.x = vb.x();
        o.twist.twist.linear.y = vb.y();
        o.twist.twist.linear.z = vb.z();
        o.twist.twist.angular.x = v.omega_body_radps.x();
        o.twist.twist.angular.y = v.omega_body_radps.y();
        o.twist.twist.angular.z = v.omega_body_radps.z();
        pending_odom.push_back(o);
      }
      if (fix_every && sample % fix_every == 0) {
        sensor_msgs::NavSatFix f;
        f.header.stamp = clock_base + ros::Duration(s.t_board_s);  // kept with ~publish_clock
        f.header.frame_id = "base_link";
        f.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
        f.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
        f.latitude = s.lat_deg;
        f.longitude = s.lon_deg;
        f.altitude = s.alt_ellipsoid_m;  // above the WGS 84 ellipsoid
        f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN;  // truth: zero
        pending_fix.push_back(f);
      }
      ++sample;
    });
  }

  BoardRunner runner(*board, opt.runner);
  ros::WallTime last_count = ros::WallTime::now();
  auto publish_counts = [&]() {
    std_msgs::UInt64 m;
    m.data = runner.lineCounters().frames_sent;
    sent_pub.publish(m);
    m.data = runner.lineCounters().data_frames_sent;
    data_sent_pub.publish(m);
  };
  RunnerHooks hooks;
  hooks.should_stop = [] { return !ros::ok(); };
  hooks.info = [](const std::string& s) { ROS_INFO("virtual_board: %s", s.c_str()); };
  hooks.warn = [](const std::string& s) { ROS_WARN("virtual_board: %s", s.c_str()); };
  ros::WallTime last_clock = wall_start;
  hooks.after_write = [&]() {
    if (opt.publish_clock) {
      ros::WallTime w = ros::WallTime::now();
      if ((w - last_clock).toSec() >= 0.005) {  // at most 200 Hz of /clock
        last_clock = w;
        rosgraph_msgs::Clock c;
        c.clock = clock_base + ros::Duration(runner.boardTime_s());
        clock_pub.publish(c);
      }
    }
    if (!pending_odom.empty() || !pending_fix.empty()) {
      // the frames of these samples were just written
      const ros::Time now = opt.publish_clock ? ros::Time() : ros::Time::now();
      for (nav_msgs::Odometry& o : pending_odom) {
        if (!opt.publish_clock) o.header.stamp = now;
        truth_pub.publish(o);
      }
      for (sensor_msgs::NavSatFix& f : pending_fix) {
        if (!opt.publish_clock) f.header.stamp = now;
        fix_pub.publish(f);
      }
      pending_odom.clear();
      pending_fix.clear();
    }
    ros::WallTime w = ros::WallTime::now();
    if ((w - last_count).toSec() >= 1.0) {
      last_count = w;
      publish_counts();
    }
  };

  ROS_INFO("virtual_board: %s, seed %llu, %.0f Hz, speed %.2fx%s%s", opt.replay_bag.empty() ? "simulated flight" : "replay",
           static_cast<unsigned long long>(opt.sim.line.seed), opt.sim.imu_rate_hz, opt.runner.speed,
           opt.sim.line.faults.faults.empty() ? "" : ", faults: ",
           opt.sim.line.faults.describe().c_str());
  if (!runner.run(hooks, error)) {
    ROS_FATAL("virtual_board: %s", error.c_str());
    return 1;
  }
  publish_counts();
  csv.close();
  const LineCounters& lc = runner.lineCounters();
  const BoardCounters& bc = board->counters();
  char summary[640];
  std::snprintf(summary, sizeof summary, "virtual_board: done after %.1f s board time: frames_sent %llu (D %llu, G %llu), discarded %llu, "
           "overflowed %llu, dropped_by_fault %llu, truncated %llu, garbled %llu, garbage_bytes %llu, "
           "disconnects %u, commands %llu (bad %llu)",
           runner.boardTime_s(), (unsigned long long)lc.frames_sent, (unsigned long long)lc.data_frames_sent,
           (unsigned long long)lc.gps_frames_sent, (unsigned long long)lc.frames_discarded,
           (unsigned long long)lc.frames_overflowed, (unsigned long long)bc.dropped_by_fault,
           (unsigned long long)bc.truncated_by_fault, (unsigned long long)bc.garbled_by_fault,
           (unsigned long long)bc.garbage_bytes, runner.disconnects(), (unsigned long long)bc.commands,
           (unsigned long long)bc.bad_commands);
  // after Ctrl-C / SIGTERM roscpp's logging is already shut down: print it ourselves
  if (ros::ok()) {
    ROS_INFO("%s", summary);
  } else {
    std::printf("%s\n", summary);
    std::fflush(stdout);
  }
  // give latched counts a moment to reach late subscribers
  ros::WallDuration(0.2).sleep();
  return 0;
}
