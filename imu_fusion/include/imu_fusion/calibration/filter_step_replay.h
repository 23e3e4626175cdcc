// Filter gain tuning as in the thesis (3.4.4, figures 9-11): the board rests in a
// tilted pose (roll 92 deg there), the Mahony filter starts from a different estimate
// (level), and the step response of the estimated angle gives rise time, overshoot and
// settling time for a given Kp/Ki. The replay runs the stack's own Mahony filter
// (imu_fusion/orientation/mahony.h, default parameters apart from kp and ki) on a
// recording, or on a simulated still board.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "imu_fusion/calibration/step_response.h"

namespace imu_fusion {
namespace calibration {

struct ImuReplaySample {
  double t_s = 0.0;
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, +g up at rest
  bool has_mag = false;
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();         // any unit
};

struct StepReplayOptions {
  double kp = 1.0;
  double ki = 0.0;
  double initial_roll_deg = 0.0;   // the filter's starting estimate
  double initial_pitch_deg = 0.0;
  int angle = -1;                  // 0 roll, 1 pitch, 2 yaw, -1: the one that changes most
  bool use_mag = false;            // feed magnetometer readings (heading) too
  StepMetricsOptions metrics;
};

struct StepReplay {
  bool ok = false;
  std::string error;
  int angle = 0;
  std::vector<double> t_s;         // from the first replayed sample
  std::vector<double> angle_deg;   // estimated angle, unwrapped
  StepMetrics metrics;
};

StepReplay replayMahonyStep(const std::vector<ImuReplaySample>& samples, const StepReplayOptions& options);

// A board resting at roll/pitch for duration_s at rate_hz: accelerometer noise
// accel_noise_mps2, gyro noise gyro_noise_radps and a constant gyro bias, fixed seed.
std::vector<ImuReplaySample> simulateStillBoard(double roll_deg, double pitch_deg, double duration_s,
                                                double rate_hz, std::uint32_t seed = 1,
                                                double accel_noise_mps2 = 0.05,
                                                double gyro_noise_radps = 0.005,
                                                double gyro_bias_radps = 0.0);

const char* angleName(int angle);  // "roll", "pitch", "yaw"

}  // namespace calibration
}  // namespace imu_fusion
