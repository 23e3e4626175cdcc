// ULog replay through the altitude core and comparison with EKF2 (see header).
#include "baro_altitude/ulog_altitude_compare.h"

#include <algorithm>
#include <cmath>

namespace baro_altitude {

namespace {

enum class Kind { kPressure, kTemperature, kGps, kAccel };
struct Input {
  int64_t t_us;
  Kind kind;
  double value, variance, hdop;
};

// Linear interpolation of a time series (t sorted); clamps at the ends.
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (t.empty()) return NAN;
  if (at <= t.front()) return v.front();
  if (at >= t.back()) return v.back();
  const size_t i = std::upper_bound(t.begin(), t.end(), at) - t.begin();
  const double a = (at - t[i - 1]) / (t[i] - t[i - 1]);
  return v[i - 1] + a * (v[i] - v[i - 1]);
}

// Vertical (up) acceleration from body specific force (FRD) and attitude (FRD -> NED, w x y z).
double verticalAcceleration(const double f[3], const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // Third row of the rotation matrix body -> NED.
  const double r20 = 2.0 * (x * z - w * y), r21 = 2.0 * (y * z + w * x), r22 = 1.0 - 2.0 * (x * x + y * y);
  const double f_down = r20 * f[0] + r21 * f[1] + r22 * f[2];  // -g at rest
  return -(f_down + isa::kGravity);
}

}  // namespace

AltitudeEstimatorConfig<double> ulogReplayConfig() {
  AltitudeEstimatorConfig<double> c;
  c.reference.mode = ReferenceMode::kGps;
  c.reference.averaging_time_s = 0.5;
  c.reference.gps_reference_time_s = 1.0;
  c.reference.gps_reference_max_stddev_m = 10.0;
  c.kalman.baro_stddev_m = 0.3;
  return c;
}

UlogComparison compareWithEkf2(const ULogReader& log, const AltitudeEstimatorConfig<double>& config) {
  UlogComparison r;
  const ULogReader::Topic* air = log.topic("vehicle_air_data");
  const ULogReader::Topic* gps = log.topic("vehicle_gps_position");
  const ULogReader::Topic* lpos = log.topic("vehicle_local_position");
  if (!air || !lpos) {
    r.error = "log lacks vehicle_air_data or vehicle_local_position";
    return r;
  }
  std::vector<Input> inputs;
  for (size_t i = 0; i < air->size(); ++i) {
    const int64_t t = static_cast<int64_t>(air->timestamp(i));
    inputs.push_back({t, Kind::kTemperature, air->value(i, "baro_temp_celcius"), 0, 0});
    inputs.push_back({t, Kind::kPressure, air->value(i, "baro_pressure_pa"), 0, 0});
    ++r.baro_samples;
  }
  if (gps) {
    for (size_t i = 0; i < gps->size(); ++i) {
      if (gps->value(i, "fix_type") < 3) continue;  // no 3D fix: no altitude
      const double epv = gps->value(i, "epv");
      inputs.push_back({static_cast<int64_t>(gps->timestamp(i)), Kind::kGps, gps->value(i, "alt") * 1e-3,
                        std::isfinite(epv) && epv > 0 ? epv * epv : -1.0, gps->value(i, "hdop")});
      ++r.gps_samples;
    }
  }
  const ULogReader::Topic* imu = log.topic("sensor_combined");
  const ULogReader::Topic* att = log.topic("vehicle_attitude");
  if (config.use_imu && imu && att && att->size() > 0) {
    std::vector<double> at;
    for (size_t j = 0; j < att->size(); ++j) at.push_back(static_cast<double>(att->timestamp(j)));
    for (size_t i = 0; i < imu->size(); ++i) {
      const double t = static_cast<double>(imu->timestamp(i));
      // Nearest attitude sample at or before t.
      size_t j = std::upper_bound(at.begin(), at.end(), t) - at.begin();
      if (j == 0) continue;
      --j;
      const double q[4] = {att->value(j, "q", 0), att->value(j, "q", 1), att->value(j, "q", 2), att->value(j, "q", 3)};
      const double f[3] = {imu->value(i, "accelerometer_m_s2", 0), imu->value(i, "accelerometer_m_s2", 1),
                           imu->value(i, "accelerometer_m_s2", 2)};
      inputs.push_back({static_cast<int64_t>(t), Kind::kAccel, verticalAcceleration(f, q), 0, 0});
      ++r.imu_samples;
    }
  }
  std::stable_sort(inputs.begin(), inputs.end(), [](const Input& a, const Input& b) { return a.t_us < b.t_us; });

  // EKF2 reference series.
  std::vector<double> et, ez;
  double ref_alt = 0.0;
  for (size_t i = 0; i < lpos->size(); ++i) {
    if (lpos->value(i, "z_valid") < 0.5) continue;
    et.push_back(static_cast<double>(lpos->timestamp(i)) * 1e-6);
    ez.push_back(-lpos->value(i, "z"));
    r.ekf_z_global = lpos->value(i, "z_global") > 0.5;
    ref_alt = lpos->value(i, "ref_alt");
  }
  if (et.size() < 2) {
    r.error = "EKF2 altitude not valid in the log";
    return r;
  }

  AltitudeEstimator<double> est(config);
  unsigned seq = 0;
  double t0 = NAN, ekf0 = 0, se_f = 0, se_b = 0, se_g = 0, msl_sum = 0;
  unsigned n_g = 0;
  double ekf_min = 1e9, ekf_max = -1e9;
  double gps0 = NAN;
  for (const Input& in : inputs) {
    InputError e = InputError::kNone;
    switch (in.kind) {
      case Kind::kPressure: e = est.addPressure(in.t_us, in.value); break;
      case Kind::kTemperature: e = est.addTemperature(in.t_us, in.value); break;
      case Kind::kGps: e = est.addGps(in.t_us, in.value, in.variance, in.hdop); break;
      case Kind::kAccel: e = est.addVerticalAcceleration(in.t_us, in.value); break;
    }
    if (e != InputError::kNone) ++r.rejected_inputs;
    const double t = in.t_us * 1e-6;
    if (in.kind == Kind::kGps && std::isfinite(t0)) {
      const double ekf_rel = interpolate(et, ez, t) - ekf0;
      if (!std::isfinite(gps0)) gps0 = in.value - ekf_rel;  // GPS's own start level
      const double d = (in.value - gps0) - ekf_rel;
      se_g += d * d;
      ++n_g;
    }
    if (est.outputSequence() == seq) continue;
    seq = est.outputSequence();
    const auto s = est.solution();
    if (!s.valid) continue;
    const double ekf = interpolate(et, ez, t);
    if (!std::isfinite(t0)) {
      t0 = t;
      ekf0 = ekf;
    }
    // Heights above the start point (the core's own; they stay put when the GPS
    // reference replaces the provisional one).
    UlogComparison::Sample smp{t, s.altitude_relative_m, est.baroSolution().altitude_relative_m, ekf - ekf0};
    r.samples.push_back(smp);
    se_f += (smp.fused_rel_m - smp.ekf_rel_m) * (smp.fused_rel_m - smp.ekf_rel_m);
    se_b += (smp.baro_rel_m - smp.ekf_rel_m) * (smp.baro_rel_m - smp.ekf_rel_m);
    r.fused_max_abs_m = std::max(r.fused_max_abs_m, std::fabs(smp.fused_rel_m - smp.ekf_rel_m));
    ekf_min = std::min(ekf_min, smp.ekf_rel_m);
    ekf_max = std::max(ekf_max, smp.ekf_rel_m);
    msl_sum += s.altitude_msl_m - (ekf + ref_alt);
    r.duration_s = t - t0;
  }
  r.outputs = static_cast<unsigned>(r.samples.size());
  if (r.outputs == 0) {
    r.error = "the altitude core produced no output";
    return r;
  }
  r.fused_rmse_m = std::sqrt(se_f / r.outputs);
  r.baro_rmse_m = std::sqrt(se_b / r.outputs);
  r.gps_rmse_m = n_g ? std::sqrt(se_g / n_g) : NAN;
  r.ekf_span_m = ekf_max - ekf_min;
  r.fused_minus_ekf_msl_mean_m = r.ekf_z_global ? msl_sum / r.outputs : NAN;
  r.gps_gated = est.solution().gps_rejected_count;
  r.final_baro_bias_m = est.solution().baro_bias_m;
  r.ok = true;
  return r;
}

}  // namespace baro_altitude
