// Replay of a real recording as board frames: samples in SI units (accelerometer m/s^2,
// gyroscope rad/s, magnetometer tesla) are turned into the board's raw counts with the
// inverse of the driver's default calibration (counts = round(si / scale), no offset,
// no clipping: the text protocol has no range limit) and written as D frames at the
// recording's own timing, ts from its stamps. So the driver's output equals the
// recording within half a count of quantization.
#pragma once

#include <cstdint>
#include <vector>

#include "imu_board_driver/sim/board_engine.h"
#include "imu_board_driver/sim/sensor_models.h"

namespace imu_board {
namespace sim {

struct RecordedSample {
  double stamp_s;
  double accel_mps2[3];
  double gyro_radps[3];
  bool has_mag;
  double mag_tesla[3];
};

struct ReplayScales {
  double accel_mps2_per_count = kAccelMps2PerCount;
  double gyro_radps_per_count = kGyroRadpsPerCount;
  double mag_tesla_per_count = kMagTeslaPerCount;
};

struct ReplayCounts {
  double t_s;  // since the first sample
  int64_t ax, ay, az, gx, gy, gz;
  bool has_mag;
  int64_t mx, my, mz;
};

// The conversion, exposed for tests: samples sorted by stamp; non-finite values are
// rejected (returns false with the index in bad_index).
bool convertRecording(const std::vector<RecordedSample>& in, const ReplayScales& scales,
                      std::vector<ReplayCounts>& out, size_t& bad_index);

struct ReplayConfig {
  LineConfig line;
  bool loop = false;
  double lead_in_s = 0.5;  // first sample this long after the start (or after S1)
};

class ReplayBoard : public BoardEngine {
 public:
  ReplayBoard(const ReplayConfig& config, std::vector<ReplayCounts> samples);

  void runUntil(double t_s, OutputQueue& out) override;
  bool finished() const override;
  size_t sampleCount() const { return samples_.size(); }
  size_t samplesSent() const { return sent_; }

 private:
  void emitSample(const ReplayCounts& s, double t_board_s, OutputQueue& out);
  void emitDue(double t_s, OutputQueue& out);

  ReplayConfig config_;
  std::vector<ReplayCounts> samples_;
  double period_s_ = 0.01;  // mean spacing, used between loops
  bool started_ = false;
  double start_s_ = 0.0;    // board time of sample 0 of the current loop
  double loop_offset_s_ = 0.0;
  size_t next_ = 0;
  size_t sent_ = 0;
  bool have_last_ = false;
  ReplayCounts last_{};
  double last_t_s_ = 0.0;
  bool logged_ = false;
  std::vector<Command> commands_;
};

}  // namespace sim
}  // namespace imu_board
