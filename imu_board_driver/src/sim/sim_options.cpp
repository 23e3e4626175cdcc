#include "imu_board_driver/sim/sim_options.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace imu_board {
namespace sim {
namespace {

bool parseDouble(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(v);
}
bool parseBool(const std::string& s, bool& v) {
  if (s == "true" || s == "True" || s == "1") { v = true; return true; }
  if (s == "false" || s == "False" || s == "0") { v = false; return true; }
  return false;
}
std::string fmt(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

}  // namespace

const std::vector<VirtualBoardOptions::Info>& VirtualBoardOptions::table() {
  static const std::vector<Info> t = {
      {"port", "path", "symlink to the pty the driver opens"},
      {"unit", "", "which hardware unit: seeds the sensors' errors (biases, scale errors, hard/soft iron), fixed per unit; 1 matches config/virtual_board_calibration.yaml"},
      {"seed", "", "seed of the run's random processes: noise, gyro bias walk, GPS, faults (same unit and seed, same stream)"},
      {"hidden", "bool", "draw what a real board hides from unit and seed: misalignment, gyro bias temperature drift, barometer coefficient, mounting, site, field, weather, warm-up, correlated GPS errors and latency (overrides those options)"},
      {"session", "text", "flight, or calibration: the thesis's calibration session (rest, six positions, turns, sphere, warm-up) with an L frame at each phase"},
      {"calibration_turn_deg", "deg", "calibration session: angle of the measured turn about each axis (180 or 360 in the thesis)"},
      {"duration_s", "s", "length of the simulated flight, ground phases included (>= about 90)"},
      {"speed", "x", "board seconds per wall second (10: ten times faster than real time)"},
      {"rate_hz", "Hz", "accelerometer and gyroscope rate: one D frame per sample while streaming"},
      {"gather_rate_hz", "Hz", "rate of the raw frames answering G<count>"},
      {"cooked_rate_hz", "Hz", "streamed frames carry the board's own estimate (its truth: quaternion + altP, fix + hdop, position + velocity, a group per frame in turn) at this rate; 0: raw frames only"},
      {"mag_rate_hz", "Hz", "magnetometer rate"},
      {"baro_rate_hz", "Hz", "barometer rate"},
      {"start_lat_deg", "deg", "latitude of the start point"},
      {"start_lon_deg", "deg", "longitude of the start point"},
      {"start_alt_m", "m", "altitude of the start point above mean sea level"},
      {"geoid_separation_m", "m", "geoid height: ellipsoidal altitude = MSL + this"},
      {"gps_outage_start_s", "s", "flight time of the GPS outage; negative: mid-flight"},
      {"gps_outage_duration_s", "s", "length of the GPS outage; 0 disables it"},
      {"hdop_burst_start_s", "s", "flight time of an HDOP burst; negative: none"},
      {"hdop_burst_duration_s", "s", "length of the HDOP burst"},
      {"hdop_burst_value", "", "HDOP during the burst (noise scales with it)"},
      {"gps_white_sigma_m_per_hdop", "m", "white GPS position noise per horizontal axis per unit HDOP"},
      {"gps_walk_sigma_m_per_hdop", "m", "Gauss-Markov GPS position error per horizontal axis per unit HDOP"},
      {"weather_drift_pa_per_s", "Pa/s", "true pressure drift (weather), e.g. -0.1667 for -1 hPa in 10 min"},
      {"baro_temperature_coeff_pa_per_degc", "Pa/degC", "barometer error per degree of warm-up"},
      {"baro_warmup_degc", "degC", "how much the barometer warms up after power-on"},
      {"faults", "spec", "faults to inject: kind@time_s:amount, ... (garbage, drop, truncate, disconnect, wrongbaud)"},
      {"loop", "bool", "fly again when the flight (or the replay) ends"},
      {"stream_on_start", "bool", "stream at once like the board's button; false: wait (still on the ground) for S1"},
      {"frame_checksum", "bool", "append the optional *HH frame checksum"},
      {"crlf", "bool", "end every frame with CR LF"},
      {"ts_start_us", "us", "board clock at power-on (set near 4294967295 to test the wrap)"},
      {"n_start", "", "the first D frame carries n_start + 1 (set near 65535 to test the wrap)"},
      {"clock_drift_ppm", "ppm", "the board's clock runs fast by this"},
      {"batch_period_s", "s", "wall time between batches of frames written to the pty"},
      {"max_run_s", "s", "stop after this much board time; 0: no limit"},
      {"exit_at_end", "bool", "exit when the flight or replay is over (and everything is written)"},
      {"truth_csv", "path", "write the truth of every sample as CSV; empty: no file"},
      {"truth_csv_every_n", "", "write every n-th sample only"},
      {"truth_rate_hz", "Hz", "rate of virtual_board/truth (nav_msgs/Odometry)"},
      {"truth_fix_rate_hz", "Hz", "rate of virtual_board/truth_fix (sensor_msgs/NavSatFix)"},
      {"print_truth_calibration", "bool", "print the sensors' true calibration (YAML) at start"},
      {"truth_calibration_yaml", "path", "write the true calibration (YAML, driver schema) there"},
      {"site_yaml", "path", "write the field as its user knows it (charted declination, YAML over config/) there"},
      {"replay_bag", "path", "replay this bag's IMU and magnetometer as board frames instead of flying"},
      {"replay_imu_topic", "topic", "sensor_msgs/Imu topic of the replayed bag"},
      {"replay_mag_topic", "topic", "sensor_msgs/MagneticField topic (tesla) of the replayed bag"},
      {"replay_lead_in_s", "s", "first replayed sample this long after the start (or after S1)"},
      {"publish_clock", "bool", "node only: publish /clock (start wall time + board time) for use_sim_time, so speed > 1 runs the whole stack faster"},
  };
  return t;
}

bool VirtualBoardOptions::set(const std::string& name, const std::string& v, std::string& error) {
  double d = 0.0;
  bool b = false;
  auto num = [&](double& target, double lo, double hi) {
    if (!parseDouble(v, d) || d < lo || d > hi) {
      error = name + ": '" + v + "' is not a number in [" + fmt(lo) + ", " + fmt(hi) + "]";
      return false;
    }
    target = d;
    return true;
  };
  auto flag = [&](bool& target) {
    if (!parseBool(v, b)) {
      error = name + ": '" + v + "' is not a boolean";
      return false;
    }
    target = b;
    return true;
  };
  const double inf = 1e300;
  if (name == "port") { if (v.empty()) { error = "port: empty"; return false; } runner.port = v; return true; }
  if (name == "unit") {
    if (!parseDouble(v, d) || d < 0 || d != std::floor(d) || d > 9007199254740992.0) { error = "unit: not a non-negative integer"; return false; }
    sim.unit = static_cast<uint64_t>(d);
    return true;
  }
  if (name == "seed") {
    if (!parseDouble(v, d) || d < 0 || d != std::floor(d)) { error = "seed: not a non-negative integer"; return false; }
    sim.line.seed = static_cast<uint64_t>(d);
    return true;
  }
  if (name == "hidden") return flag(sim.hidden);
  if (name == "session") {
    if (v == "flight") { sim.session = SimulatedBoardConfig::Session::kFlight; return true; }
    if (v == "calibration") { sim.session = SimulatedBoardConfig::Session::kCalibration; return true; }
    error = "session: '" + v + "' is neither flight nor calibration";
    return false;
  }
  if (name == "calibration_turn_deg") return num(sim.calibration_session.turn_deg, 10.0, 3600.0);
  if (name == "duration_s") return num(sim.flight.duration_s, 1.0, 1e6);
  if (name == "speed") return num(runner.speed, 0.01, 1000.0);
  if (name == "rate_hz") return num(sim.imu_rate_hz, 1.0, 20000.0);
  if (name == "gather_rate_hz") return num(sim.gather_rate_hz, 0.1, 20000.0);
  if (name == "cooked_rate_hz") return num(sim.cooked_rate_hz, 0.0, 20000.0);
  if (name == "mag_rate_hz") return num(sim.sensors.mag.rate_hz, 0.1, 1000.0);
  if (name == "baro_rate_hz") return num(sim.sensors.baro.rate_hz, 0.1, 1000.0);
  if (name == "start_lat_deg") return num(sim.geo.start_lat_deg, -89.0, 89.0);
  if (name == "start_lon_deg") return num(sim.geo.start_lon_deg, -180.0, 180.0);
  if (name == "start_alt_m") return num(sim.geo.start_alt_msl_m, -400.0, 8000.0);
  if (name == "geoid_separation_m") return num(sim.geo.geoid_separation_m, -120.0, 120.0);
  if (name == "gps_outage_start_s") return num(sim.gps.outage_start_s, -inf, inf);
  if (name == "gps_outage_duration_s") return num(sim.gps.outage_duration_s, 0.0, inf);
  if (name == "hdop_burst_start_s") return num(sim.gps.hdop_burst_start_s, -inf, inf);
  if (name == "hdop_burst_duration_s") return num(sim.gps.hdop_burst_duration_s, 0.0, inf);
  if (name == "hdop_burst_value") return num(sim.gps.hdop_burst_value, 0.5, 99.9);
  if (name == "gps_white_sigma_m_per_hdop") return num(sim.gps.white_sigma_m_per_hdop, 0.0, 100.0);
  if (name == "gps_walk_sigma_m_per_hdop") return num(sim.gps.walk_sigma_m_per_hdop, 0.0, 100.0);
  if (name == "weather_drift_pa_per_s") return num(sim.sensors.baro.weather_drift_pa_per_s, -100.0, 100.0);
  if (name == "baro_temperature_coeff_pa_per_degc") return num(sim.sensors.baro.temperature_coeff_pa_per_degc, -1000.0, 1000.0);
  if (name == "baro_warmup_degc") return num(sim.sensors.baro.warmup_degc, -50.0, 50.0);
  if (name == "faults") return sim.line.faults.parse(v, error);
  if (name == "loop") return flag(sim.loop);
  if (name == "stream_on_start") return flag(sim.line.stream_on_start);
  if (name == "frame_checksum") return flag(sim.line.frame_checksum);
  if (name == "crlf") return flag(sim.line.crlf);
  if (name == "ts_start_us") {
    double x;
    if (!num(x, 0.0, 4294967295.0)) return false;
    sim.line.ts_start_us = static_cast<uint32_t>(x);
    return true;
  }
  if (name == "n_start") {
    double x;
    if (!num(x, 0.0, 65535.0)) return false;
    sim.line.n_start = static_cast<uint16_t>(x);
    return true;
  }
  if (name == "clock_drift_ppm") return num(sim.line.clock_drift_ppm, -1000.0, 1000.0);
  if (name == "batch_period_s") return num(runner.batch_period_s, 0.0001, 0.1);
  if (name == "max_run_s") return num(runner.max_run_s, 0.0, inf);
  if (name == "exit_at_end") return flag(runner.exit_at_end);
  if (name == "truth_csv") { truth_csv = v; return true; }
  if (name == "truth_csv_every_n") {
    double x;
    if (!num(x, 1.0, 1e6)) return false;
    truth_csv_every_n = static_cast<unsigned>(x);
    return true;
  }
  if (name == "truth_rate_hz") return num(truth_rate_hz, 0.0, 20000.0);
  if (name == "truth_fix_rate_hz") return num(truth_fix_rate_hz, 0.0, 20000.0);
  if (name == "print_truth_calibration") return flag(print_truth_calibration);
  if (name == "truth_calibration_yaml") { truth_calibration_yaml = v; return true; }
  if (name == "site_yaml") { site_yaml = v; return true; }
  if (name == "replay_bag") { replay_bag = v; return true; }
  if (name == "replay_imu_topic") { replay_imu_topic = v; return true; }
  if (name == "replay_mag_topic") { replay_mag_topic = v; return true; }
  if (name == "replay_lead_in_s") return num(replay_lead_in_s, 0.0, 60.0);
  if (name == "publish_clock") return flag(publish_clock);
  error = "unknown option '" + name + "'";
  return false;
}

std::string VirtualBoardOptions::get(const std::string& name) const {
  auto tf = [](bool b) { return std::string(b ? "true" : "false"); };
  if (name == "port") return runner.port;
  if (name == "unit") return std::to_string(sim.unit);
  if (name == "seed") return std::to_string(sim.line.seed);
  if (name == "hidden") return tf(sim.hidden);
  if (name == "session") return sim.session == SimulatedBoardConfig::Session::kCalibration ? "calibration" : "flight";
  if (name == "calibration_turn_deg") return fmt(sim.calibration_session.turn_deg);
  if (name == "duration_s") return fmt(sim.flight.duration_s);
  if (name == "speed") return fmt(runner.speed);
  if (name == "rate_hz") return fmt(sim.imu_rate_hz);
  if (name == "gather_rate_hz") return fmt(sim.gather_rate_hz);
  if (name == "cooked_rate_hz") return fmt(sim.cooked_rate_hz);
  if (name == "mag_rate_hz") return fmt(sim.sensors.mag.rate_hz);
  if (name == "baro_rate_hz") return fmt(sim.sensors.baro.rate_hz);
  if (name == "start_lat_deg") return fmt(sim.geo.start_lat_deg);
  if (name == "start_lon_deg") return fmt(sim.geo.start_lon_deg);
  if (name == "start_alt_m") return fmt(sim.geo.start_alt_msl_m);
  if (name == "geoid_separation_m") return fmt(sim.geo.geoid_separation_m);
  if (name == "gps_outage_start_s") return fmt(sim.gps.outage_start_s);
  if (name == "gps_outage_duration_s") return fmt(sim.gps.outage_duration_s);
  if (name == "hdop_burst_start_s") return fmt(sim.gps.hdop_burst_start_s);
  if (name == "hdop_burst_duration_s") return fmt(sim.gps.hdop_burst_duration_s);
  if (name == "hdop_burst_value") return fmt(sim.gps.hdop_burst_value);
  if (name == "gps_white_sigma_m_per_hdop") return fmt(sim.gps.white_sigma_m_per_hdop);
  if (name == "gps_walk_sigma_m_per_hdop") return fmt(sim.gps.walk_sigma_m_per_hdop);
  if (name == "weather_drift_pa_per_s") return fmt(sim.sensors.baro.weather_drift_pa_per_s);
  if (name == "baro_temperature_coeff_pa_per_degc") return fmt(sim.sensors.baro.temperature_coeff_pa_per_degc);
  if (name == "baro_warmup_degc") return fmt(sim.sensors.baro.warmup_degc);
  if (name == "faults") return sim.line.faults.describe();
  if (name == "loop") return tf(sim.loop);
  if (name == "stream_on_start") return tf(sim.line.stream_on_start);
  if (name == "frame_checksum") return tf(sim.line.frame_checksum);
  if (name == "crlf") return tf(sim.line.crlf);
  if (name == "ts_start_us") return std::to_string(sim.line.ts_start_us);
  if (name == "n_start") return std::to_string(sim.line.n_start);
  if (name == "clock_drift_ppm") return fmt(sim.line.clock_drift_ppm);
  if (name == "batch_period_s") return fmt(runner.batch_period_s);
  if (name == "max_run_s") return fmt(runner.max_run_s);
  if (name == "exit_at_end") return tf(runner.exit_at_end);
  if (name == "truth_csv") return truth_csv;
  if (name == "truth_csv_every_n") return std::to_string(truth_csv_every_n);
  if (name == "truth_rate_hz") return fmt(truth_rate_hz);
  if (name == "truth_fix_rate_hz") return fmt(truth_fix_rate_hz);
  if (name == "print_truth_calibration") return tf(print_truth_calibration);
  if (name == "truth_calibration_yaml") return truth_calibration_yaml;
  if (name == "site_yaml") return site_yaml;
  if (name == "replay_bag") return replay_bag;
  if (name == "replay_imu_topic") return replay_imu_topic;
  if (name == "replay_mag_topic") return replay_mag_topic;
  if (name == "replay_lead_in_s") return fmt(replay_lead_in_s);
  if (name == "publish_clock") return tf(publish_clock);
  return "";
}

bool VirtualBoardOptions::validate(std::string& error) const {
  if (sim.gather_rate_hz > sim.imu_rate_hz) {
    error = "gather_rate_hz must not exceed rate_hz";
    return false;
  }
  return true;
}

}  // namespace sim
}  // namespace imu_board
