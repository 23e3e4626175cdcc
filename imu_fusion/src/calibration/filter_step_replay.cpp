// Replays IMU samples through the stack's Mahony filter from a chosen starting estimate.
#include "imu_fusion/calibration/filter_step_replay.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "imu_fusion/orientation/mahony.h"
#include "imu_fusion/gravity.h"

namespace imu_fusion {
namespace calibration {
namespace {
constexpr double kDegPerRad = 180.0 / M_PI;
constexpr double kGravity = kStandardGravityMps2;

// Specific force (up, g) seen by a board at roll/pitch: R^T e_z with R = Ry(p) Rx(r).
Eigen::Vector3d upInBody(double roll_rad, double pitch_rad) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX())).toRotationMatrix();
  return r.transpose() * Eigen::Vector3d::UnitZ();
}
}  // namespace

const char* angleName(int angle) { return angle == 0 ? "roll" : angle == 1 ? "pitch" : "yaw"; }

StepReplay replayMahonyStep(const std::vector<ImuReplaySample>& samples, const StepReplayOptions& o) {
  StepReplay r;
  if (samples.size() < 10) {
    r.error = "too few samples to replay: " + std::to_string(samples.size());
    return r;
  }
  if (!(o.kp >= 0) || !(o.ki >= 0) || !std::isfinite(o.kp) || !std::isfinite(o.ki)) {
    r.error = "kp and ki must be finite and non-negative";
    return r;
  }
  using Filter = orientation::Mahony<double>;
  Filter::Params params;
  params.kp = o.kp;
  params.ki = o.ki;
  Filter filter(params);
  // The filter aligns itself on its first accelerometer reading: a synthetic first
  // reading of the starting pose sets the wrong initial estimate of the thesis's test.
  const Eigen::Vector3d up0 =
      kGravity * upInBody(o.initial_roll_deg / kDegPerRad, o.initial_pitch_deg / kDegPerRad);
  const double zero[3] = {0, 0, 0};
  double dt0 = 0.01;
  if (samples.size() > 1 && samples[1].t_s > samples[0].t_s) dt0 = samples[1].t_s - samples[0].t_s;
  filter.update(zero, up0.data(), dt0);

  std::vector<std::vector<double>> angles(3);
  double prev[3] = {0, 0, 0}, unwrap[3] = {0, 0, 0};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ImuReplaySample& s = samples[i];
    double dt = dt0;
    if (i > 0) {
      dt = s.t_s - samples[i - 1].t_s;
      if (!(dt > 0)) {
        r.error = "time does not increase at sample " + std::to_string(i);
        return r;
      }
    }
    if (o.use_mag && s.has_mag)
      filter.update(s.gyro_radps.data(), s.accel_mps2.data(), s.mag.data(), dt);
    else
      filter.update(s.gyro_radps.data(), s.accel_mps2.data(), dt);
    const orientation::Euler<double> e = orientation::eulerFromQuat(filter.quaternion());
    const double now[3] = {e.roll_rad * kDegPerRad, e.pitch_rad * kDegPerRad, e.yaw_rad * kDegPerRad};
    for (int k = 0; k < 3; ++k) {
      if (i > 0) {
        double d = now[k] - prev[k];
        if (d > 180) unwrap[k] -= 360;
        if (d < -180) unwrap[k] += 360;
      }
      prev[k] = now[k];
      angles[k].push_back(now[k] + unwrap[k]);
    }
    r.t_s.push_back(s.t_s - samples.front().t_s);
  }
  r.angle = o.angle;
  if (r.angle < 0 || r.angle > 2) {
    double best = -1;
    for (int k = 0; k < 3; ++k) {
      const double change = std::fabs(angles[k].back() - angles[k].front());
      if (change > best) best = change, r.angle = k;
    }
  }
  r.angle_deg = angles[r.angle];
  // The step starts at the estimate the filter was started with.
  StepMetricsOptions mo = o.metrics;
  if (std::isnan(mo.initial_value)) {
    const double init[3] = {o.initial_roll_deg, o.initial_pitch_deg, 0.0};
    mo.initial_value = r.angle < 2 ? init[r.angle] : r.angle_deg.front();
  }
  r.metrics = computeStepMetrics(r.t_s, r.angle_deg, mo);
  if (!r.metrics.ok) {
    r.error = "step metrics of the " + std::string(angleName(r.angle)) + " response: " + r.metrics.error;
    return r;
  }
  r.ok = true;
  return r;
}

std::vector<ImuReplaySample> simulateStillBoard(double roll_deg, double pitch_deg, double duration_s,
                                                double rate_hz, std::uint32_t seed, double accel_noise_mps2,
                                                double gyro_noise_radps, double gyro_bias_radps) {
  std::vector<ImuReplaySample> out;
  if (!(rate_hz > 0) || !(duration_s > 0)) return out;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d up = kGravity * upInBody(roll_deg / kDegPerRad, pitch_deg / kDegPerRad);
  const std::size_t n = static_cast<std::size_t>(duration_s * rate_hz) + 1;
  for (std::size_t i = 0; i < n; ++i) {
    ImuReplaySample s;
    s.t_s = static_cast<double>(i) / rate_hz;
    for (int k = 0; k < 3; ++k) {
      s.accel_mps2(k) = up(k) + accel_noise_mps2 * n01(rng);
      s.gyro_radps(k) = gyro_bias_radps + gyro_noise_radps * n01(rng);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace calibration
}  // namespace imu_fusion
