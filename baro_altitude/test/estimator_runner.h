// Feeds a FlightSimulation through an AltitudeEstimator and scores it against the truth.
#ifndef BARO_ALTITUDE_TEST_ESTIMATOR_RUNNER_H
#define BARO_ALTITUDE_TEST_ESTIMATOR_RUNNER_H

#include <cmath>
#include <vector>

#include "baro_altitude/altitude_estimator.h"
#include "flight_simulation.h"

namespace baro_altitude_test {

struct OutputSample {
  double t_s, fused_m, fused_variance_m2, fused_speed_mps, baro_m, truth_m, truth_speed_mps;
  baro_altitude::Source source;
};

struct RunResult {
  std::vector<OutputSample> outputs;   // one per fused output
  double gps_rmse_m = 0.0;             // raw GPS fixes against the truth
  unsigned gps_fixes = 0;
  unsigned rejected_inputs = 0;
  unsigned gps_rejected = 0;
};

template <typename Scalar>
RunResult runEstimator(const FlightSimulation& sim, const baro_altitude::AltitudeEstimatorConfig<Scalar>& cfg) {
  using baro_altitude::InputError;
  baro_altitude::AltitudeEstimator<Scalar> est(cfg);
  RunResult r;
  double gps_se = 0.0;
  unsigned last_seq = 0;
  for (const Event& e : sim.events()) {
    InputError err = InputError::kNone;
    switch (e.type) {
      case EventType::kPressure: err = est.addPressure(e.t_us, Scalar(e.value)); break;
      case EventType::kTemperature: err = est.addTemperature(e.t_us, Scalar(e.value)); break;
      case EventType::kAccel:
        if (cfg.use_imu) err = est.addVerticalAcceleration(e.t_us, Scalar(e.value));
        break;
      case EventType::kGps: {
        err = est.addGps(e.t_us, Scalar(e.value), Scalar(e.variance), Scalar(e.hdop));
        const double d = e.value - sim.altitudeAt(e.t_us * 1e-6);
        gps_se += d * d;
        ++r.gps_fixes;
        break;
      }
    }
    if (err != InputError::kNone) ++r.rejected_inputs;
    if (est.outputSequence() != last_seq) {
      last_seq = est.outputSequence();
      const auto s = est.solution();
      const auto b = est.baroSolution();
      const double t = e.t_us * 1e-6;
      r.outputs.push_back({t, double(s.altitude_msl_m), double(s.altitude_msl_variance_m2),
                           double(s.vertical_speed_mps), double(b.altitude_msl_m), sim.altitudeAt(t),
                           sim.speedAt(t), s.source});
    }
  }
  r.gps_rmse_m = r.gps_fixes ? std::sqrt(gps_se / r.gps_fixes) : 0.0;
  r.gps_rejected = est.solution().gps_rejected_count;
  return r;
}

// RMSE of fused (or baro-only) altitude over outputs with t in [t0, t1).
inline double rmse(const RunResult& r, bool baro, double t0 = 0.0, double t1 = 1e18) {
  double se = 0.0;
  unsigned n = 0;
  for (const auto& o : r.outputs) {
    if (o.t_s < t0 || o.t_s >= t1) continue;
    const double d = (baro ? o.baro_m : o.fused_m) - o.truth_m;
    se += d * d;
    ++n;
  }
  return n ? std::sqrt(se / n) : NAN;
}

inline double maxAbsError(const RunResult& r, double t0, double t1) {
  double m = 0.0;
  for (const auto& o : r.outputs)
    if (o.t_s >= t0 && o.t_s < t1) m = std::fmax(m, std::fabs(o.fused_m - o.truth_m));
  return m;
}

inline double speedRmse(const RunResult& r, double t0 = 0.0) {
  double se = 0.0;
  unsigned n = 0;
  for (const auto& o : r.outputs) {
    if (o.t_s < t0) continue;
    const double d = o.fused_speed_mps - o.truth_speed_mps;
    se += d * d;
    ++n;
  }
  return n ? std::sqrt(se / n) : NAN;
}

template <typename Scalar>
baro_altitude::AltitudeEstimatorConfig<Scalar> simConfigFor(const SimConfig& sc) {
  baro_altitude::AltitudeEstimatorConfig<Scalar> c;
  c.reference.mode = baro_altitude::ReferenceMode::kKnownAltitude;
  c.reference.reference_altitude_m = Scalar(sc.start_altitude_m);
  c.kalman.baro_stddev_m = Scalar(sc.baro_noise_m);
  return c;
}

}  // namespace baro_altitude_test

#endif  // BARO_ALTITUDE_TEST_ESTIMATOR_RUNNER_H
