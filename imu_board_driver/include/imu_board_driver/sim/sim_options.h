// Every setting of the virtual board by name, in one table shared by the ROS node
// (private parameters ~name) and the ROS-free capture tool (--name=value), with its
// default, unit and meaning (also printed by `virtual_board_capture --help`).
#pragma once

#include <string>
#include <vector>

#include "imu_board_driver/sim/board_runner.h"
#include "imu_board_driver/sim/replay_board.h"
#include "imu_board_driver/sim/simulated_board.h"

namespace imu_board {
namespace sim {

struct VirtualBoardOptions {
  SimulatedBoardConfig sim;
  RunnerConfig runner;
  ReplayScales replay_scales;
  std::string replay_bag;              // non-empty: replay this bag instead of flying
  std::string replay_imu_topic = "/imu/data_raw";
  std::string replay_mag_topic = "/imu/mag";
  std::string truth_csv;               // non-empty: write the truth there
  unsigned truth_csv_every_n = 1;
  double truth_rate_hz = 50.0;         // virtual_board/truth (nav_msgs/Odometry)
  double truth_fix_rate_hz = 10.0;     // virtual_board/truth_fix (sensor_msgs/NavSatFix)
  bool print_truth_calibration = false;
  std::string truth_calibration_yaml;  // non-empty: write the true calibration there
  std::string site_yaml;               // non-empty: write the field as its user knows it there
  double replay_lead_in_s = 0.5;
  bool publish_clock = false;          // node: publish /clock = start time + board time

  struct Info {
    const char* name;
    const char* unit;
    const char* meaning;
  };
  static const std::vector<Info>& table();
  // Sets one option from text ("true"/"false"/"1"/"0" for booleans); false with a message.
  bool set(const std::string& name, const std::string& value, std::string& error);
  // The current value as text.
  std::string get(const std::string& name) const;
  // Checks the combination (call after the last set); false with a message.
  bool validate(std::string& error) const;
};

}  // namespace sim
}  // namespace imu_board
