#include "imu_board_driver/sim/replay_board.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace imu_board {
namespace sim {

bool convertRecording(const std::vector<RecordedSample>& in, const ReplayScales& sc,
                      std::vector<ReplayCounts>& out, size_t& bad_index) {
  out.clear();
  out.reserve(in.size());
  if (in.empty()) return true;
  const double t0 = in.front().stamp_s;
  for (size_t i = 0; i < in.size(); ++i) {
    const RecordedSample& s = in[i];
    bool finite = std::isfinite(s.stamp_s);
    for (int k = 0; k < 3; ++k) {
      finite = finite && std::isfinite(s.accel_mps2[k]) && std::isfinite(s.gyro_radps[k]);
      if (s.has_mag) finite = finite && std::isfinite(s.mag_tesla[k]);
    }
    if (!finite || (i > 0 && s.stamp_s < in[i - 1].stamp_s)) {
      bad_index = i;
      return false;
    }
    ReplayCounts c;
    c.t_s = s.stamp_s - t0;
    c.ax = std::llround(s.accel_mps2[0] / sc.accel_mps2_per_count);
    c.ay = std::llround(s.accel_mps2[1] / sc.accel_mps2_per_count);
    c.az = std::llround(s.accel_mps2[2] / sc.accel_mps2_per_count);
    c.gx = std::llround(s.gyro_radps[0] / sc.gyro_radps_per_count);
    c.gy = std::llround(s.gyro_radps[1] / sc.gyro_radps_per_count);
    c.gz = std::llround(s.gyro_radps[2] / sc.gyro_radps_per_count);
    c.has_mag = s.has_mag;
    c.mx = s.has_mag ? std::llround(s.mag_tesla[0] / sc.mag_tesla_per_count) : 0;
    c.my = s.has_mag ? std::llround(s.mag_tesla[1] / sc.mag_tesla_per_count) : 0;
    c.mz = s.has_mag ? std::llround(s.mag_tesla[2] / sc.mag_tesla_per_count) : 0;
    out.push_back(c);
  }
  return true;
}

ReplayBoard::ReplayBoard(const ReplayConfig& config, std::vector<ReplayCounts> samples)
    : BoardEngine(config.line), config_(config), samples_(std::move(samples)) {
  if (samples_.empty()) throw std::invalid_argument("replay: the recording has no samples");
  if (samples_.size() > 1) period_s_ = samples_.back().t_s / static_cast<double>(samples_.size() - 1);
  if (!(period_s_ > 0.0)) period_s_ = 0.01;
  started_ = config.line.stream_on_start;
  start_s_ = config.lead_in_s;
  commands_.reserve(8);
}

bool ReplayBoard::finished() const { return !config_.loop && next_ >= samples_.size(); }

void ReplayBoard::emitSample(const ReplayCounts& s, double t_board_s, OutputQueue& out) {
  DataFrameWriter w;
  w.addInt("ts", tsAt(t_board_s));
  w.addInt("n", nextN());
  w.addInt("ax", s.ax);
  w.addInt("ay", s.ay);
  w.addInt("az", s.az);
  w.addInt("gx", s.gx);
  w.addInt("gy", s.gy);
  w.addInt("gz", s.gz);
  if (s.has_mag) {
    w.addInt("mx", s.mx);
    w.addInt("my", s.my);
    w.addInt("mz", s.mz);
  }
  emitData(w, t_board_s, out);
}

void ReplayBoard::runUntil(double t_s, OutputQueue& out) {
  if (!logged_) {
    logged_ = true;
    char text[96];
    std::snprintf(text, sizeof text, "virtual board replaying %zu samples%s", samples_.size(),
                  started_ ? "" : ", waiting for S1");
    emitLog('L', text, 0.0, out);
  }
  takeCommands(commands_);
  for (const Command& c : commands_) {
    if (c.code == 'S') {
      streaming_ = c.arg == 1;
      if (streaming_ && !started_) {
        started_ = true;
        start_s_ = t_s + config_.lead_in_s;
      }
      emitLog('L', streaming_ ? "streaming (replay)" : "streaming stopped", t_s, out);
    } else if (c.code == 'R' && c.arg == 1 && have_last_) {
      emitSample(last_, t_s, out);
    } else if (c.code == '?') {
      emitLog('E', "bad command (expected R1..R3, G<1..100000>, S0/S1)", t_s, out);
    } else {
      emitLog('E', "not available while replaying a recording (only S0/S1 and R1)", t_s, out);
    }
  }
  if (started_) emitDue(t_s, out);
  applyFaults(t_s, out);
}

void ReplayBoard::emitDue(double t_s, OutputQueue& out) {
  while (true) {
    if (next_ >= samples_.size()) {
      if (!config_.loop) return;
      loop_offset_s_ += samples_.back().t_s + period_s_;
      next_ = 0;
    }
    const ReplayCounts& s = samples_[next_];
    double t = start_s_ + loop_offset_s_ + s.t_s;
    if (t > t_s) return;
    applyFaults(t, out);
    ++counters_.ticks;
    if (streaming_) {
      emitSample(s, t, out);
      ++sent_;
    }
    last_ = s;
    have_last_ = true;
    last_t_s_ = t;
    ++next_;
  }
}

}  // namespace sim
}  // namespace imu_board
