#include "imu_board_driver/sim/bag_recording.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/MagneticField.h>

#include <algorithm>

namespace imu_board {
namespace sim {

bool readBagRecording(const std::string& path, const std::string& imu_topic, const std::string& mag_topic,
                      std::vector<RecordedSample>& out, std::string& error) {
  struct Mag {
    double t;
    double b[3];
  };
  std::vector<Mag> mags;
  out.clear();
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{imu_topic, mag_topic}));
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTopic() == imu_topic) {
        sensor_msgs::Imu::ConstPtr imu = m.instantiate<sensor_msgs::Imu>();
        if (!imu) continue;
        RecordedSample s{};
        s.stamp_s = imu->header.stamp.isZero() ? m.getTime().toSec() : imu->header.stamp.toSec();
        s.accel_mps2[0] = imu->linear_acceleration.x;
        s.accel_mps2[1] = imu->linear_acceleration.y;
        s.accel_mps2[2] = imu->linear_acceleration.z;
        s.gyro_radps[0] = imu->angular_velocity.x;
        s.gyro_radps[1] = imu->angular_velocity.y;
        s.gyro_radps[2] = imu->angular_velocity.z;
        out.push_back(s);
      } else {
        sensor_msgs::MagneticField::ConstPtr mag = m.instantiate<sensor_msgs::MagneticField>();
        if (!mag) continue;
        double t = mag->header.stamp.isZero() ? m.getTime().toSec() : mag->header.stamp.toSec();
        mags.push_back({t, {mag->magnetic_field.x, mag->magnetic_field.y, mag->magnetic_field.z}});
      }
    }
  } catch (const rosbag::BagException& e) {
    error = "cannot read bag " + path + ": " + e.what();
    return false;
  }
  if (out.empty()) {
    error = "bag " + path + " has no sensor_msgs/Imu on " + imu_topic;
    return false;
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RecordedSample& a, const RecordedSample& b) { return a.stamp_s < b.stamp_s; });
  std::stable_sort(mags.begin(), mags.end(), [](const Mag& a, const Mag& b) { return a.t < b.t; });
  size_t j = 0;
  for (RecordedSample& s : out) {
    s.has_mag = false;
    while (j < mags.size() && mags[j].t <= s.stamp_s + 1e-6) {
      for (int k = 0; k < 3; ++k) s.mag_tesla[k] = mags[j].b[k];
      s.has_mag = true;
      ++j;
    }
  }
  return true;
}

}  // namespace sim
}  // namespace imu_board
