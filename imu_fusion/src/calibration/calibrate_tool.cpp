// calibrate_tool: the offline calibration computations behind scripts/calibrate.
//   calibrate_tool mag   --csv FILE [--unit gauss|uT|tesla|counts] [--method ellipsoid|minmax]
//   calibrate_tool acc   --csv FILE [--unit g|mps2|counts] [--gravity-mps2 9.80665]
//                        [--method auto|six|ellipsoid|aligned] [--poses] [--still-rel-std 0.01]
//                        [--still-window-s 0.5] [--min-still-s 1]
//   calibrate_tool gyro  --csv FILE [--unit dps|radps|counts] [--max-std X]
//                        [--rotation-deg A --axis x|y|z [--offset x,y,z]]
//   calibrate_tool baro  --csv FILE [--reference-temp-degc 20] [--min-span-degc 1] [--weather-trend]
//                        [--known-altitude-m H]
//   calibrate_tool gains (--csv FILE | --simulate-step-deg A | --series FILE) --kp K --ki K
//                        [--initial-roll-deg R] [--initial-pitch-deg P] [--angle roll|pitch|yaw]
//                        [--use-mag] [--duration-s 20] [--rate-hz 100] [--response-out FILE]
// CSV: `t_s,x,y,z` with a header line (acc --poses: `x,y,z`, one averaged pose a row;
// baro: `t_s,p_pa,t_degc`; gains --csv: `t_s,gx,gy,gz,ax,ay,az[,mx,my,mz]` in rad/s and
// m/s^2; gains --series: `t_s,angle_deg`).
// Prints one JSON line on stdout; on bad input an error on stderr and exit code 2
// (1 for a wrong command line). Values are in the input's unit; "counts_per_unit" lets
// the caller convert offsets into the driver's counts.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "imu_fusion/calibration/accelerometer_calibration.h"
#include "imu_fusion/calibration/barometer_calibration.h"
#include "imu_fusion/calibration/csv_table.h"
#include "imu_fusion/calibration/ellipsoid_fit.h"
#include "imu_fusion/calibration/filter_step_replay.h"
#include "imu_fusion/calibration/gyroscope_calibration.h"
#include "imu_fusion/calibration/magnetometer_calibration.h"
#include "imu_fusion/calibration/step_response.h"
#include "imu_fusion/gravity.h"

using namespace imu_fusion::calibration;

namespace {

// The board's datasheet scales (board-protocol.md section 4).
constexpr double kStandardGravity = imu_fusion::kStandardGravityMps2;
constexpr double kAccelMps2PerCount = 0.0039 * kStandardGravity;  // ADXL345
constexpr double kGyroCountsPerDps = 14.375;                      // ITG-3200
constexpr double kMagCountsPerGauss = 1090.0;                     // HMC5883L gain 1

struct UsageError {
  std::string message;
};

class Args {
 public:
  Args(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) {
      std::string a = argv[i];
      if (a.rfind("--", 0) != 0) throw UsageError{"unexpected argument " + a};
      a = a.substr(2);
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        values_[a.substr(0, eq)] = a.substr(eq + 1);
      } else if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
        values_[a] = argv[++i];
      } else {
        values_[a] = "";
      }
    }
  }
  bool has(const std::string& k) const { return values_.count(k) > 0; }
  std::string str(const std::string& k, const std::string& def = "") {
    used_[k] = true;
    return has(k) ? values_.at(k) : def;
  }
  double num(const std::string& k, double def) {
    used_[k] = true;
    if (!has(k)) return def;
    char* end = nullptr;
    const double v = std::strtod(values_.at(k).c_str(), &end);
    if (values_.at(k).empty() || *end != '\0' || !std::isfinite(v)) throw UsageError{"--" + k + " needs a number"};
    return v;
  }
  bool flag(const std::string& k) {
    used_[k] = true;
    return has(k);
  }
  void checkAllUsed() const {
    for (const auto& kv : values_)
      if (!used_.count(kv.first)) throw UsageError{"unknown option --" + kv.first};
  }

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> used_;
};

class Json {
 public:
  Json& key(const std::string& k) {
    s_ << (first_ ? "{" : ", ") << '"' << k << "\": ";
    first_ = false;
    return *this;
  }
  Json& num(const std::string& k, double v) {
    key(k);
    number(v);
    return *this;
  }
  Json& integer(const std::string& k, long long v) {
    key(k);
    s_ << v;
    return *this;
  }
  Json& boolean(const std::string& k, bool v) {
    key(k);
    s_ << (v ? "true" : "false");
    return *this;
  }
  Json& text(const std::string& k, const std::string& v) {
    key(k);
    s_ << '"';
    for (char c : v) {
      if (c == '"' || c == '\\') s_ << '\\';
      s_ << c;
    }
    s_ << '"';
    return *this;
  }
  Json& vec(const std::string& k, const Eigen::Vector3d& v) {
    key(k);
    s_ << '[';
    for (int i = 0; i < 3; ++i) {
      if (i) s_ << ", ";
      number(v(i));
    }
    s_ << ']';
    return *this;
  }
  Json& mat(const std::string& k, const Eigen::Matrix3d& m) {
    key(k);
    s_ << '[';
    for (int r = 0; r < 3; ++r) {
      s_ << (r ? ", [" : "[");
      for (int c = 0; c < 3; ++c) {
        if (c) s_ << ", ";
        number(m(r, c));
      }
      s_ << ']';
    }
    s_ << ']';
    return *this;
  }
  std::string str() const { return s_.str() + "}"; }

 private:
  void number(double v) {
    if (!std::isfinite(v)) {
      s_ << "null";
      return;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    s_ << buf;
  }
  std::ostringstream s_;
  bool first_ = true;
};

struct BadInput {
  std::string message;
};

// t_s,x,y,z -> times and vectors.
void readSeries(const std::string& path, std::vector<double>& t, std::vector<Eigen::Vector3d>& v) {
  CsvTable table;
  std::string error;
  if (!readCsvTable(path, 4, table, error)) throw BadInput{error};
  for (const auto& row : table.rows) {
    t.push_back(row[0]);
    v.emplace_back(row[1], row[2], row[3]);
  }
}

double countsPerUnit(const std::string& sensor, const std::string& unit) {
  if (unit == "counts") return 1.0;
  if (sensor == "mag") {
    if (unit == "gauss") return kMagCountsPerGauss;
    if (unit == "uT") return kMagCountsPerGauss / 100.0;
    if (unit == "tesla") return kMagCountsPerGauss * 1e4;
  } else if (sensor == "acc") {
    if (unit == "g") return kStandardGravity / kAccelMps2PerCount;
    if (unit == "mps2") return 1.0 / kAccelMps2PerCount;
  } else if (sensor == "gyro") {
    if (unit == "dps") return kGyroCountsPerDps;
    if (unit == "radps") return kGyroCountsPerDps * 180.0 / M_PI;
  }
  throw UsageError{"unknown --unit " + unit + " for " + sensor};
}

std::string magCommand(Args& args) {
  const std::string unit = args.str("unit", "gauss");
  const double cpu = countsPerUnit("mag", unit);
  const std::string method = args.str("method", "ellipsoid");
  const std::string csv = args.str("csv");
  EllipsoidFitOptions o = magnetometerFitOptions();
  o.min_points = static_cast<std::size_t>(args.num("min-points", 50));
  args.checkAllUsed();
  if (csv.empty()) throw UsageError{"mag needs --csv FILE"};
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  readSeries(csv, t, v);
  EllipsoidFit fit;
  if (method == "ellipsoid")
    fit = fitEllipsoid(v, o);
  else if (method == "minmax")
    fit = fitHardIronMinMax(v, o.min_points);
  else
    throw UsageError{"--method must be ellipsoid or minmax"};
  if (!fit.ok) throw BadInput{"magnetometer calibration failed: " + fit.error};
  Json j;
  j.vec("offset", fit.offset).mat("matrix", fit.matrix).num("magnitude_spread_pct", fit.magnitude_spread_pct)
      .num("raw_magnitude_spread_pct", fit.raw_magnitude_spread_pct).text("sensor", "mag").text("method", method)
      .text("unit", unit).num("counts_per_unit", cpu).num("field_magnitude", fit.radius)
      .integer("points", static_cast<long long>(v.size())).integer("points_used", static_cast<long long>(fit.points_used))
      .integer("outliers_dropped", static_cast<long long>(fit.outliers_dropped)).num("spread_ratio", fit.spread_ratio)
      .num("motion_snr", fit.motion_snr).num("offset_uncertainty_pct", 100 * fit.offset_uncertainty);
  return j.str();
}

std::string accCommand(Args& args) {
  const std::string unit = args.str("unit", "g");
  const double cpu = countsPerUnit("acc", unit);
  const double gravity_mps2 = args.num("gravity-mps2", kStandardGravity);
  if (!(gravity_mps2 > 9.7 && gravity_mps2 < 9.9)) throw UsageError{"--gravity-mps2 must be a local gravity (9.7..9.9)"};
  const double gravity = unit == "g" ? gravity_mps2 / kStandardGravity
                         : unit == "mps2" ? gravity_mps2 : gravity_mps2 / kAccelMps2PerCount;
  const std::string method = args.str("method", "auto");
  const bool poses_csv = args.flag("poses");
  StillDetectionOptions still;
  still.max_relative_std = args.num("still-rel-std", 0.01);
  still.window_s = args.num("still-window-s", 0.5);
  still.min_duration_s = args.num("min-still-s", 1.0);
  const std::string csv = args.str("csv");
  args.checkAllUsed();
  if (csv.empty()) throw UsageError{"acc needs --csv FILE"};
  std::vector<AccelPose> poses;
  if (poses_csv) {
    CsvTable table;
    std::string error;
    if (!readCsvTable(csv, 3, table, error)) throw BadInput{error};
    for (const auto& row : table.rows) {
      const std::size_t k = row.size() - 3;  // last three columns
      poses.push_back(AccelPose{Eigen::Vector3d(row[k], row[k + 1], row[k + 2]), 1});
    }
  } else {
    std::vector<double> t;
    std::vector<Eigen::Vector3d> v;
    readSeries(csv, t, v);
    poses = posesFromSegments(findStillSegments(t, v, still));
  }
  AccelCalibration c;
  if (method == "six") {
    c = calibrateAccelSixPosition(poses, gravity);
  } else if (method == "ellipsoid") {
    c = calibrateAccelEllipsoid(poses, gravity, EllipsoidModel::kGeneral);
  } else if (method == "aligned") {
    c = calibrateAccelEllipsoid(poses, gravity, EllipsoidModel::kAxisAligned);
  } else if (method == "auto") {
    // The ellipsoid when there are enough poses, the thesis's six positions otherwise.
    c = calibrateAccelEllipsoid(poses, gravity, EllipsoidModel::kGeneral);
    if (!c.ok) {
      const std::string ellipsoid_error = c.error;
      c = calibrateAccelSixPosition(poses, gravity);
      if (!c.ok) c.error = ellipsoid_error + "; and " + c.error;
    }
  } else {
    throw UsageError{"--method must be auto, six, ellipsoid or aligned"};
  }
  if (!c.ok) throw BadInput{"accelerometer calibration failed (" + std::to_string(poses.size()) + " still poses): " + c.error};
  Json j;
  j.vec("offset", c.offset).vec("gain", c.gain).mat("matrix", c.matrix)
      .num("magnitude_spread_pct", c.magnitude_spread_pct).num("raw_magnitude_spread_pct", c.raw_magnitude_spread_pct)
      .num("max_gravity_error_pct", c.max_gravity_error_pct).text("sensor", "acc").text("method", c.method)
      .boolean("full_matrix", c.full_matrix).text("unit", unit).num("counts_per_unit", cpu).num("gravity", gravity)
      .integer("poses", static_cast<long long>(c.poses));
  return j.str();
}

std::string gyroCommand(Args& args) {
  const std::string unit = args.str("unit", "dps");
  const double cpu = countsPerUnit("gyro", unit);
  const double dps = kGyroCountsPerDps / cpu;  // input units per deg/s
  const double max_std = args.num("max-std", 1.0 * dps);
  const bool gain_mode = args.has("rotation-deg");
  const double rotation_deg = args.num("rotation-deg", 0);
  const std::string axis_name = args.str("axis", gain_mode ? "" : "z");
  const std::string offset_text = args.str("offset");
  const std::string csv = args.str("csv");
  args.checkAllUsed();
  if (csv.empty()) throw UsageError{"gyro needs --csv FILE"};
  std::vector<double> t;
  std::vector<Eigen::Vector3d> v;
  readSeries(csv, t, v);
  Json j;
  if (!gain_mode) {
    const GyroOffset o = estimateGyroOffset(v, max_std);
    if (!o.ok) throw BadInput{"gyroscope offset failed: " + o.error};
    j.vec("offset", o.offset).vec("std", o.std).text("sensor", "gyro").text("method", "offset").text("unit", unit)
        .num("counts_per_unit", cpu).integer("samples", static_cast<long long>(o.samples));
    return j.str();
  }
  const int axis = axis_name == "x" ? 0 : axis_name == "y" ? 1 : axis_name == "z" ? 2 : -1;
  if (axis < 0) throw UsageError{"--axis x|y|z is needed with --rotation-deg"};
  Eigen::Vector3d offset;
  std::string offset_source = "given";
  if (!offset_text.empty()) {
    std::istringstream s(offset_text);
    char c1 = 0, c2 = 0;
    if (!(s >> offset(0) >> c1 >> offset(1) >> c2 >> offset(2)) || c1 != ',' || c2 != ',')
      throw UsageError{"--offset needs x,y,z"};
  } else {
    StillDetectionOptions still;
    still.max_std = max_std;
    const GyroOffset o = gyroOffsetFromStillSegments(t, v, still, 10.0 * dps);
    if (!o.ok) throw BadInput{"gyroscope offset for the rotation failed: " + o.error};
    offset = o.offset;
    offset_source = "still_periods";
  }
  const double known = rotation_deg * dps;  // input unit x s
  const GyroGain g = estimateGyroGain(t, v, offset, axis, known);
  if (!g.ok) throw BadInput{"gyroscope gain failed: " + g.error};
  Eigen::Vector3d gain = Eigen::Vector3d::Constant(NAN);
  gain(axis) = g.gain;
  j.vec("offset", offset).vec("gain", gain).text("axis", axis_name).num("axis_gain", g.gain)
      .vec("integrated", g.integrated).num("known_angle", known).boolean("reversed", g.reversed)
      .text("offset_source", offset_source).text("sensor", "gyro").text("method", "rotation").text("unit", unit)
      .num("counts_per_unit", cpu);
  return j.str();
}

std::string baroCommand(Args& args) {
  const double reference = args.num("reference-temp-degc", 20.0);
  const double min_span = args.num("min-span-degc", 1.0);
  const bool qnh = args.has("known-altitude-m");
  const double altitude = args.num("known-altitude-m", 0.0);
  const bool trend = args.flag("weather-trend");
  const std::string csv = args.str("csv");
  args.checkAllUsed();
  if (csv.empty()) throw UsageError{"baro needs --csv FILE (t_s,p_pa,t_degc)"};
  CsvTable table;
  std::string error;
  if (!readCsvTable(csv, 3, table, error)) throw BadInput{error};
  std::vector<double> p, temp, time;
  for (const auto& row : table.rows) time.push_back(row[0]), p.push_back(row[1]), temp.push_back(row[2]);
  // --weather-trend: a pressure trend in time fitted beside the temperature coefficient
  const BaroTemperatureFit f = trend ? fitBaroTemperatureAndTrend(p, temp, time, reference, min_span)
                                     : fitBaroTemperatureCoefficient(p, temp, reference, min_span);
  Json j;
  if (f.ok) {
    j.num("temperature_coefficient_pa_per_degc", f.coefficient_pa_per_degc)
        .num("reference_temperature_degc", f.reference_temperature_degc).num("r_squared", f.r_squared)
        .num("residual_std_pa", f.residual_std_pa).num("temperature_span_degc", f.temperature_span_degc)
        .num("pressure_at_reference_pa", f.pressure_at_reference_pa);
    if (trend) j.num("weather_trend_pa_per_s", f.trend_pa_per_s);
  } else if (!qnh) {
    throw BadInput{"barometer temperature coefficient failed: " + f.error};
  }
  if (qnh) {
    // Mean pressure, compensated to the reference temperature when the coefficient is known.
    double mean_p = 0, mean_t = 0;
    for (std::size_t i = 0; i < p.size(); ++i) mean_p += p[i], mean_t += temp[i];
    mean_p /= static_cast<double>(p.size());
    mean_t /= static_cast<double>(p.size());
    if (f.ok) mean_p -= f.coefficient_pa_per_degc * (mean_t - reference);
    const double p0 = seaLevelPressurePa(mean_p, altitude);
    if (!std::isfinite(p0)) throw BadInput{"no sea-level pressure: pressure or altitude out of range"};
    j.num("sea_level_pressure_pa", p0).num("mean_pressure_pa", mean_p).num("known_altitude_m", altitude);
    if (!f.ok) j.text("temperature_coefficient_note", f.error);
  }
  j.text("sensor", "baro").integer("samples", static_cast<long long>(p.size()));
  return j.str();
}

std::string gainsCommand(Args& args) {
  StepReplayOptions o;
  if (!args.has("kp") || !args.has("ki")) throw UsageError{"gains needs --kp and --ki"};
  o.kp = args.num("kp", 1.0);
  o.ki = args.num("ki", 0.0);
  o.initial_roll_deg = args.num("initial-roll-deg", 0.0);
  o.initial_pitch_deg = args.num("initial-pitch-deg", 0.0);
  const std::string angle = args.str("angle", "auto");
  o.angle = angle == "roll" ? 0 : angle == "pitch" ? 1 : angle == "yaw" ? 2 : angle == "auto" ? -1 : -2;
  if (o.angle == -2) throw UsageError{"--angle must be roll, pitch, yaw or auto"};
  o.use_mag = args.flag("use-mag");
  o.metrics.settling_band = args.num("settling-band-pct", 2.0) / 100.0;
  const std::string csv = args.str("csv"), series = args.str("series"), out = args.str("response-out");
  const bool simulate = args.has("simulate-step-deg");
  const double step_deg = args.num("simulate-step-deg", 92.0);
  const double duration = args.num("duration-s", 20.0), rate = args.num("rate-hz", 100.0);
  args.checkAllUsed();
  std::vector<double> t, y;
  StepMetrics m;
  std::string source;
  int angle_index = o.angle;
  if (!series.empty()) {
    CsvTable table;
    std::string error;
    if (!readCsvTable(series, 2, table, error)) throw BadInput{error};
    for (const auto& row : table.rows) t.push_back(row[0]), y.push_back(row[1]);
    m = computeStepMetrics(t, y, o.metrics);
    if (!m.ok) throw BadInput{"step metrics failed: " + m.error};
    source = "series";
  } else {
    std::vector<ImuReplaySample> samples;
    if (simulate) {
      samples = simulateStillBoard(step_deg, 0.0, duration, rate);
      source = "simulated";
    } else if (!csv.empty()) {
      CsvTable table;
      std::string error;
      if (!readCsvTable(csv, 7, table, error)) throw BadInput{error};
      for (const auto& row : table.rows) {
        ImuReplaySample s;
        s.t_s = row[0];
        s.gyro_radps << row[1], row[2], row[3];
        s.accel_mps2 << row[4], row[5], row[6];
        if (row.size() >= 10) {
          s.has_mag = true;
          s.mag << row[7], row[8], row[9];
        }
        samples.push_back(s);
      }
      source = "replay";
    } else {
      throw UsageError{"gains needs --csv FILE, --series FILE or --simulate-step-deg A"};
    }
    const StepReplay r = replayMahonyStep(samples, o);
    if (!r.ok) throw BadInput{"filter replay failed: " + r.error};
    t = r.t_s;
    y = r.angle_deg;
    m = r.metrics;
    angle_index = r.angle;
  }
  if (!out.empty()) {
    std::ofstream f(out);
    f << "t_s,angle_deg\n";
    for (std::size_t i = 0; i < t.size(); ++i) f << t[i] << ',' << y[i] << '\n';
    if (!f) throw BadInput{"cannot write " + out};
  }
  Json j;
  j.num("kp", o.kp).num("ki", o.ki).text("angle", angle_index >= 0 ? angleName(angle_index) : "series")
      .num("initial_deg", m.initial).num("final_deg", m.final).num("rise_time_s", m.rise_time_s)
      .num("overshoot_pct", m.overshoot_pct).num("settling_time_s", m.settling_time_s).boolean("settled", m.settled)
      .num("peak_deg", m.peak_value).num("peak_time_s", m.peak_time_s).text("source", source)
      .num("settling_band_pct", 100.0 * o.metrics.settling_band);
  return j.str();
}

void usage() {
  std::fprintf(stderr,
               "usage: calibrate_tool mag|acc|gyro|baro|gains --csv FILE [options]\n"
               "  (see the comment at the top of calibrate_tool.cpp or imu_fusion/README.md)\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage();
    return 1;
  }
  const std::string command = argv[1];
  try {
    Args args(argc, argv, 2);
    std::string line;
    if (command == "mag") line = magCommand(args);
    else if (command == "acc") line = accCommand(args);
    else if (command == "gyro") line = gyroCommand(args);
    else if (command == "baro") line = baroCommand(args);
    else if (command == "gains") line = gainsCommand(args);
    else throw UsageError{"unknown command " + command};
    std::printf("%s\n", line.c_str());
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "calibrate_tool: %s\n", e.message.c_str());
    usage();
    return 1;
  } catch (const BadInput& e) {
    std::fprintf(stderr, "calibrate_tool: error: %s\n", e.message.c_str());
    return 2;
  }
}
