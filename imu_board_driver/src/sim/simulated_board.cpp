#include "imu_board_driver/sim/simulated_board.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <random>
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

uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The configuration the board really runs: the hidden draws when asked for, and a
// calibration session without a GPS outage.
SimulatedBoardConfig prepared(const SimulatedBoardConfig& c) {
  SimulatedBoardConfig p = c.hidden ? drawHidden(c) : c;
  if (p.session == SimulatedBoardConfig::Session::kCalibration) p.gps.outage_duration_s = 0.0;
  return p;
}

}  // namespace

SimulatedBoardConfig drawHidden(const SimulatedBoardConfig& c) {
  SimulatedBoardConfig h = c;
  std::mt19937_64 unit_rng(mix(c.unit ^ 0x8008)), day_rng(mix(c.line.seed ^ 0x9009));
  auto in = [](std::mt19937_64& rng, double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  // The hardware (the unit).
  h.sensors.accel.cross_axis_max = 0.01;
  h.sensors.gyro.cross_axis_max = 0.01;
  h.sensors.gyro.bias_temp_coeff_max_dps_per_degc = 0.02;
  h.sensors.baro.temperature_coeff_pa_per_degc = in(unit_rng, -5.0, 5.0);
  h.sensors.baro.error_from_start_temperature = false;
  h.sensors.baro.error_reference_degc = in(unit_rng, 15.0, 35.0);
  Eigen::Vector3d axis(in(unit_rng, -1, 1), in(unit_rng, -1, 1), in(unit_rng, -1, 1));
  const double mount_rad = in(unit_rng, 0.5, 1.5) * M_PI / 180.0;
  h.sensors.board_from_body = Eigen::AngleAxisd(mount_rad, axis.normalized()).toRotationMatrix() * c.sensors.board_from_body;
  // The day and the field (the seed).
  h.geo.start_lat_deg = in(day_rng, 44.0, 54.0);
  h.geo.start_lon_deg = in(day_rng, -5.0, 30.0);
  h.geo.start_alt_msl_m = in(day_rng, 0.0, 600.0);
  h.geo.geoid_separation_m = in(day_rng, -30.0, 60.0);
  MagneticFieldConfig& f = h.sensors.mag.field;
  f.declination_deg = in(day_rng, -12.0, 15.0);
  f.chart_error_deg = in(day_rng, -0.5, 0.5);
  f.inclination_deg = in(day_rng, 60.0, 70.0);
  f.total_uT = in(day_rng, 46.0, 52.0);
  BaroModelConfig& b = h.sensors.baro;
  b.sea_level_pa = in(day_rng, 99500.0, 103000.0);
  b.weather_drift_pa_per_s = in(day_rng, -300.0, 300.0) / 3600.0;
  b.start_temperature_degc = in(day_rng, 5.0, 30.0);
  b.warmup_degc = in(day_rng, 7.0, 13.0);
  b.warmup_tau_s = in(day_rng, 60.0, 240.0);
  h.gps.white_sigma_m_per_hdop = 0.8;
  h.gps.walk_sigma_m_per_hdop = 1.2;
  h.gps.walk_tau_s = in(day_rng, 60.0, 300.0);
  h.gps.vertical_factor = 1.7;
  h.gps.latency_s = in(day_rng, 0.0, 0.2);
  h.flight.initial_yaw_rad = in(day_rng, -M_PI, M_PI);
  h.flight.s_turns = true;
  h.calibration_session.initial_yaw_rad = h.flight.initial_yaw_rad;
  return h;
}

SimulatedBoard::SimulatedBoard(const SimulatedBoardConfig& c_in)
    : BoardEngine(c_in.line),
      config_(prepared(c_in)),
      trajectory_(config_.flight),
      session_(config_.calibration_session),
      geodesy_(config_.geo),
      sensors_(config_.sensors, config_.unit, config_.line.seed),
      gps_(config_.gps, geodesy_, config_.line.seed, config_.flight.duration_s) {
  const SimulatedBoardConfig& c = config_;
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

double SimulatedBoard::playDuration_s() const {
  return config_.session == SimulatedBoardConfig::Session::kCalibration ? session_.duration_s()
                                                                        : trajectory_.duration_s();
}

bool SimulatedBoard::finished() const {
  if (config_.loop || !flight_started_) return false;
  return nextTick_s() - flight_start_s_ >= playDuration_s();
}

void SimulatedBoard::writeTruthYaml(std::ostream& out) const {
  truthCalibration().writeYaml(out);
  const SimulatedBoardConfig& c = config_;
  const auto old_precision = out.precision();
  out << std::setprecision(10);
  out << "world:\n"
      << "  site: {lat_deg: " << c.geo.start_lat_deg << ", lon_deg: " << c.geo.start_lon_deg
      << ", alt_msl_m: " << c.geo.start_alt_msl_m << ", geoid_separation_m: " << c.geo.geoid_separation_m << "}\n"
      << "  field: {declination_deg: " << c.sensors.mag.field.declination_deg
      << ", charted_declination_deg: " << c.sensors.mag.field.declination_deg + c.sensors.mag.field.chart_error_deg
      << ", inclination_deg: " << c.sensors.mag.field.inclination_deg << ", total_uT: " << c.sensors.mag.field.total_uT << "}\n"
      << "  weather: {sea_level_pa: " << c.sensors.baro.sea_level_pa
      << ", drift_pa_per_s: " << c.sensors.baro.weather_drift_pa_per_s << "}\n"
      << "  board_temperature: {start_degc: " << c.sensors.baro.start_temperature_degc
      << ", warmup_degc: " << c.sensors.baro.warmup_degc << ", warmup_tau_s: " << c.sensors.baro.warmup_tau_s << "}\n"
      << "  gps: {white_sigma_m_per_hdop: " << c.gps.white_sigma_m_per_hdop
      << ", walk_sigma_m_per_hdop: " << c.gps.walk_sigma_m_per_hdop << ", walk_tau_s: " << c.gps.walk_tau_s
      << ", vertical_factor: " << c.gps.vertical_factor << ", latency_s: " << c.gps.latency_s << "}\n"
      << "  initial_yaw_rad: " << c.flight.initial_yaw_rad << "\n";
  out.precision(old_precision);
}

void SimulatedBoard::writeSiteYaml(std::ostream& out) const {
  const MagneticFieldConfig& f = config_.sensors.mag.field;
  const double rad = (f.declination_deg + f.chart_error_deg) * M_PI / 180.0;
  const auto old_precision = out.precision();
  out << std::setprecision(8);
  out << "# The field as its user knows it without a survey: the magnetic declination from a\n"
         "# chart or a world magnetic model (rad, east positive). Load over config/.\n"
      << "ahrs:\n  declination: " << rad << "\n"
      << "navigation:\n  declination_rad: " << rad << "\n";
  out.precision(old_precision);
}

VehicleState SimulatedBoard::lapState(double tf, int& lap) {
  const double d = playDuration_s();
  if (config_.loop && config_.session == SimulatedBoardConfig::Session::kFlight) {
    int want = static_cast<int>(std::floor(tf / d));
    while (lap_ < want) {  // the next lap starts where this one landed, heading as it stopped
      lap_offset_ += Eigen::AngleAxisd(lap_yaw_, Eigen::Vector3d::UnitZ()) * lap_end_position_;
      lap_yaw_ += lap_yaw_change_rad_;
      ++lap_;
    }
    tf -= lap_ * d;
  }
  lap = lap_;
  if (config_.session == SimulatedBoardConfig::Session::kCalibration) return session_.stateAt(tf);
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

// One group of the board's estimate, the truth in the protocol's units and world axes
// (X north, Y east, Z up); groups in turn keep the frame under the payload limit.
void SimulatedBoard::addCooked(DataFrameWriter& w, const TruthSample& tr) {
  const int group = cooked_group_;
  cooked_group_ = (cooked_group_ + 1) % 3;
  const VehicleState& s = tr.state;
  if (group == 0) {
    const Eigen::Quaterniond& q = s.q_body_to_enu;
    w.addFloat("q1", q.w(), 6);
    w.addFloat("q2", q.x(), 6);
    w.addFloat("q3", q.y(), 6);
    w.addFloat("q4", q.z(), 6);
    w.addFloat("altP", tr.alt_msl_m, 2);
  } else if (group == 1) {
    if (tr.gps_outage) return;
    w.addFloat("latG", tr.lat_deg, 7);
    w.addFloat("lonG", tr.lon_deg, 7);
    w.addFloat("altG", tr.alt_msl_m, 2);
    w.addInt("hdop", std::lround(tr.hdop * 100.0));
  } else {
    w.addFloat("px", s.position_enu_m.y(), 2);
    w.addFloat("py", s.position_enu_m.x(), 2);
    w.addFloat("pz", s.position_enu_m.z(), 2);
    w.addFloat("vx", s.velocity_enu_mps.y(), 3);
    w.addFloat("vy", s.velocity_enu_mps.x(), 3);
    w.addFloat("vz", s.velocity_enu_mps.z(), 3);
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
    if (config_.session == SimulatedBoardConfig::Session::kCalibration && flight_started_) {
      const size_t phase = session_.phaseAt(tf);
      if (phase != session_phase_) {  // the operator's prompt, in the recording
        session_phase_ = phase;
        emitLog('L', "session: " + session_.phases()[phase].name, t, out);
      }
    }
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
      if (config_.cooked_rate_hz > 0.0 && t + 1e-9 >= next_cooked_s_) {
        addCooked(w, tr);
        next_cooked_s_ = t + 1.0 / config_.cooked_rate_hz;
      }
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
