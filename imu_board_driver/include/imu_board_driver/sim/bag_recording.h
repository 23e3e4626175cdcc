// Reads the IMU and magnetometer messages of a ROS bag into RecordedSample records for
// ReplayBoard. The one piece of the simulation that needs ROS (rosbag); it is a library
// of its own (imu_board_sim_bag) so the rest of the core stays ROS-free.
#pragma once

#include <string>
#include <vector>

#include "imu_board_driver/sim/replay_board.h"

namespace imu_board {
namespace sim {

// sensor_msgs/Imu on imu_topic, sensor_msgs/MagneticField (tesla) on mag_topic. A
// magnetometer reading goes with the IMU sample of the same stamp (within 1 us), or else
// with the first IMU sample after it. Header stamps are used (the bag's receive time
// when a header stamp is zero). Sorted by stamp. False with a message on error.
bool readBagRecording(const std::string& path, const std::string& imu_topic, const std::string& mag_topic,
                      std::vector<RecordedSample>& out, std::string& error);

}  // namespace sim
}  // namespace imu_board
