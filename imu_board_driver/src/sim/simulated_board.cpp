#include "imu_board_driver/sim/simulated_board.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace imu_board {
namespace sim {
namespace {

double yawOf(const Eigen::Quaterniond& q) {
  Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

// Roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll) (tf's convention), rad.
void rpyOf(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw) {
  Eigen::Matrix3d r = q.toRotationMatrix();
  roll = std::atan2(r(2, 1), r(2, 2));
  pitch = std::asin(std::max(-1.0, std::min(1.0, -r(2, 0))));
  yaw = std::atan2(r(1, 0), r(0, 0));
}

}  // namespace

SimulatedBoard::SimulatedBoard(const SimulatedBoardConfig& c)
    : BoardEngine(c.line),
      config_(c),
      trajectory_(c.flight),
      geodesy_(c.geo),
      sensors_(c.sensors, c.unit, c.line.seed),
      gps_(c.gps, geodesy_, c.line.seed, c.flight.duration_s) {
  if (!(c.imu_rate_hz >= 1.0 && c.imu_rate_hz <= 20000.0))
    throw std::invalid_argument("imu_rate_hz must be in 1..20000");
  if (!(c.gather_rate_hz > 0.0 && c.gather_rate_hz <= c.imu_rate_hz))
    throw std::invalid_argument("gather_rate_hz must be in (0, imu_rate_hz]");
  if (!(c.sensors.mag.rate_hz > 0.0 && c.sensors.baro.rate_hz > 0.0 && c.gps.rate_hz > 0.0))
    throw std::invalid_argument("sensor rates must be positive");
  gather_decimation_ = static_cast<uint64_t>(std::max(1.0, std::round(c.imu_rate_hz / c.gather_rate_hz)));
  sentences_.reserve(32);
  commands_.reserve(16);
  requests_.reserve(16);
  VehicleState end = trajectory_.stateAt(trajectory_.duration_s());
  lap_end_position_ = end.position_enu_m;
  lap_yaw_change_rad_ = yawOf(end.q_body_to_enu) - c.flight.initial_yaw_rad;
  flight_started_ = c.line.stream_on_start;
}

bool SimulatedBoard::finished() const {
  if (config_.loop || !flight_started_) return false;
  return nextTick_s() - flight_start_s_ >= trajectory_.duration_s();
}

VehicleState SimulatedBoard::lapState(double tf, int& lap) {
  const double d = trajectory_.duration_s();
  if (config_.loop) {
    int want = static_cast<int>(std::floor(tf / d));
    while (lap_ < want) {  // the next lap starts where this one landed, heading as it stopped
      lap_offset_ += Eigen::AngleAxisd(lap_yaw_, Eigen::Vector3d::UnitZ()) * lap_end_position_;
      lap_yaw_ += lap_yaw_change_rad_;
      ++lap_;
    }
    tf -= lap_ * d;
  }
  lap = lap_;
  VehicleState s = trajectory_.stateAt(tf);
  if (lap_ > 0) {
    Eigen::AngleAxisd rz(lap_yaw_, Eigen::Vector3d::UnitZ());
    s.position_enu_m = lap_offset_ + rz * s.position_enu_m;
    s.velocity_enu_mps = rz * s.velocity_enu_mps;
    s.accel_enu_mps2 = rz * s.accel_enu_mps2;
    s.q_body_to_enu = Eigen::Quaterniond(rz) * s.q_body_to_enu;
  }
  s.t_s = tf;
  return s;
}

void SimulatedBoard::addRaw(DataFrameWriter& w, uint32_t ts, bool all) {
  w.clear();
  w.addInt("ts", ts);
  w.addInt("n", nextN());
  w.addInt("ax", imu_.ax);
  w.addInt("ay", imu_.ay);
  w.addInt("az", imu_.az);
  w.addInt("gx", imu_.gx);
  w.addInt("gy", imu_.gy);
  w.addInt("gz", imu_.gz);
  if (have_mag_ && (mag_new_ || all)) {
    w.addInt("mx", mag_.mx);
    w.addInt("my", mag_.my);
    w.addInt("mz", mag_.mz);
    mag_new_ = false;
  }
  if (have_baro_ && (baro_new_ || all)) {
    w.addInt("p", baro_.p_pa);
    w.addInt("t", baro_.t_decidegc);
    baro_new_ = false;
  }
}

void SimulatedBoard::queueGps(const GpsFix& fix, double t_s) {
  if (sentence_head_ == sentences_.size()) {
    sentences_.clear();
    sentence_head_ = 0;
  }
  double at = t_s + config_.gps.latency_s;
  auto push = [&](size_t len, const char* text) {
    if (len == 0) return;
    PendingSentence p;
    p.at_s = at;
    p.len = static_cast<uint16_t>(len);
    std::memcpy(p.text, text, len);
    p.text[len] = '\0';
    sentences_.push_back(p);
    at += config_.gps.sentence_spacing_s;
  };
  char buf[kMaxPayloadLen + 1];
  push(writeGga(fix, buf, sizeof buf), buf);
  push(writeGsa(fix, buf, sizeof buf), buf);
  for (int i = 0; i < gsvCount(fix); ++i) push(writeGsv(fix, i, buf, sizeof buf), buf);
  push(writeRmc(fix, buf, sizeof buf), buf);
  push(writeVtg(fix, buf, sizeof buf), buf);
}

void SimulatedBoard::handleCommands(double t, OutputQueue& out) {
  takeCommands(commands_);
  char text[96];
  for (const Command& c : commands_) {
    switch (c.code) {
      case 'S':
        streaming_ = c.arg == 1;
        if (streaming_ && !flight_started_) {
          flight_started_ = true;
          flight_start_s_ = t;
        }
        std::snprintf(text, sizeof text, streaming_ ? "streaming %.0fHz" : "streaming stopped", config_.imu_rate_hz);
        emitLog('L', text, t, out);
        break;
      case 'R':
        if (!flight_started_) {  // polling also starts the flight
          flight_started_ = true;
          flight_start_s_ = t;
        }
        requests_.push_back(static_cast<int>(c.arg));
        break;
      case 'G':
        gather_left_ = c.arg;
        gather_next_tick_ = tick_;
        std::snprintf(text, sizeof text, "gather %u samples at %.0fHz", c.arg,
                      config_.imu_rate_hz / static_cast<double>(gather_decimation_));
        emitLog('L', text, t, out);
        break;
      default:
        emitLog('E', "bad command (expected R1..R3, G<1..100000>, S0/S1)", t, out);
        break;
    }
  }
}

void SimulatedBoard::runUntil(double t_end_s, OutputQueue& out) {
  const double rate = config_.imu_rate_hz;
  const double dt = 1.0 / rate;
  DataFrameWriter w;
  while (true) {
    const double t = static_cast<double>(tick_) / rate;
    if (t > t_end_s) break;
    applyFaults(t, out);
    if (!started_log_) {
      started_log_ = true;
      char text[96];
      std::snprintf(text, sizeof text, "virtual board unit %llu, seed %llu, %.0fHz%s",
                    static_cast<unsigned long long>(config_.unit),
                    static_cast<unsigned long long>(line_.seed), rate,
                    streaming_ ? ", streaming" : ", waiting for S1");
      emitLog('L', text, t, out);
    }
    handleCommands(t, out);

    // The world at this sample.
    const double tf = flight_started_ ? t - flight_start_s_ : 0.0;
    int lap = 0;
    TruthSample& tr = truth_;
    tr.state = lapState(tf, lap);
    tr.lap = lap;
    tr.t_board_s = t;
    tr.t_flight_s = tf;
    tr.ts_us = tsAt(t);
    tr.n = -1;
    geodesy_.toGeodetic(tr.state.position_enu_m, tr.lat_deg, tr.lon_deg, tr.alt_ellipsoid_m);
    tr.alt_msl_m = geodesy_.mslFromEllipsoid(tr.alt_ellipsoid_m);
    tr.sensors = sensors_.truth(tr.state, tr.alt_msl_m, t);
    const double tf_lap = tr.state.t_s;
    tr.hdop = gps_.hdopAt(tf_lap);
    tr.gps_outage = gps_.inOutage(tf_lap);

    // Sensor readings due now.
    imu_ = sensors_.imu(tr.sensors, dt, rate);
    ++counters_.ticks;
    if (t + 1e-9 >= next_mag_s_) {
      mag_ = sensors_.mag(tr.sensors);
      mag_new_ = have_mag_ = true;
      next_mag_s_ += 1.0 / config_.sensors.mag.rate_hz;
    }
    if (t + 1e-9 >= next_baro_s_) {
      baro_ = sensors_.baro(tr.sensors);
      baro_new_ = have_baro_ = true;
      next_baro_s_ += 1.0 / config_.sensors.baro.rate_hz;
    }
    if (t + 1e-9 >= next_gps_s_) {
      queueGps(gps_.fix(tr.state, t, tf_lap), t);
      next_gps_s_ += 1.0 / config_.gps.rate_hz;
    }
    // The GPS is relayed once the board works (streaming, polled, or started by the
    // button); while it waits for its first S1 the line stays quiet.
    while (sentence_head_ < sentences_.size() && sentences_[sentence_head_].at_s <= t + 1e-9) {
      const PendingSentence& p = sentences_[sentence_head_++];
      if (flight_started_) emitText('G', p.text, p.len, t, out);
    }

    // Frames of this sample.
    const uint32_t ts = tr.ts_us;
    if (gather_left_ > 0) {
      if (tick_ >= gather_next_tick_) {
        addRaw(w, ts, false);
        tr.n = lastN();
        emitData(w, t, out);
        gather_next_tick_ = tick_ + gather_decimation_;
        if (--gather_left_ == 0) emitLog('L', "gather done", t, out);
      }
    } else if (streaming_) {
      addRaw(w, ts, false);
      tr.n = lastN();
      emitData(w, t, out);
    }
    for (int kind : requests_) {
      if (kind == 1) {
        addRaw(w, ts, true);
      } else {
        w.clear();
        w.addInt("ts", ts);
        w.addInt("n", nextN());
        if (kind == 2) {
          const Eigen::Quaterniond& q = tr.state.q_body_to_enu;
          w.addFloat("q1", q.w(), 6);
          w.addFloat("q2", q.x(), 6);
          w.addFloat("q3", q.y(), 6);
          w.addFloat("q4", q.z(), 6);
        } else {
          // "raw" angles from the accelerometer and magnetometer alone (true
          // calibration applied to the noisy counts), then the true ones as "filtered".
          const TruthCalibration& cal = sensors_.truthCalibration();
          Eigen::Vector3d a, m;
          const int ac[3] = {imu_.ax, imu_.ay, imu_.az};
          const int mc[3] = {mag_.mx, mag_.my, mag_.mz};
          for (int i = 0; i < 3; ++i) {
            a[i] = cal.accel_gain[i] * (ac[i] - cal.accel_offset_counts[i]);
            m[i] = mc[i] - cal.mag_offset_counts[i];
          }
          a = config_.sensors.board_from_body.transpose() * a;
          m = config_.sensors.board_from_body.transpose() * (cal.mag_soft_iron * m);
          double roll = std::atan2(a.y(), a.z());
          double pitch = std::atan2(-a.x(), std::hypot(a.y(), a.z()));
          Eigen::Vector3d level = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                  (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * m);
          double yaw = std::atan2(level.x(), level.y()) - config_.sensors.mag.field.declination_deg * M_PI / 180.0;
          yaw = std::atan2(std::sin(yaw), std::cos(yaw));
          double r, p, y;
          rpyOf(tr.state.q_body_to_enu, r, p, y);
          w.addInt("x", std::lround(roll * 1000.0));
          w.addInt("y", std::lround(pitch * 1000.0));
          w.addInt("z", std::lround(yaw * 1000.0));
          w.addInt("x_c", std::lround(r * 1000.0));
          w.addInt("y_c", std::lround(p * 1000.0));
          w.addInt("z_c", std::lround(y * 1000.0));
        }
      }
      emitData(w, t, out);
    }
    requests_.clear();
    if (truth_cb_) truth_cb_(tr);
    ++tick_;
  }
}

}  // namespace sim
}  // namespace imu_board
