// Replays a PX4 ULog's barometer (vehicle_air_data), GPS (vehicle_gps_position)
// and optionally IMU (sensor_combined + vehicle_attitude) through the altitude
// core and compares the result with PX4 EKF2's vehicle_local_position.
//
// EKF2's altitude is -z (NED, relative to its origin), + ref_alt when z_global.
// Comparison "relative to start": every series minus its own value at the first
// fused output, EKF2 linearly interpolated to each output's time. Host-only.
#ifndef BARO_ALTITUDE_ULOG_ALTITUDE_COMPARE_H
#define BARO_ALTITUDE_ULOG_ALTITUDE_COMPARE_H

#include <string>
#include <vector>

#include "baro_altitude/altitude_estimator.h"
#include "baro_altitude/ulog_reader.h"

namespace baro_altitude {

struct UlogComparison {
  bool ok = false;
  std::string error;
  double duration_s = 0.0;          // span of the fused outputs
  unsigned baro_samples = 0, gps_samples = 0, imu_samples = 0, rejected_inputs = 0, outputs = 0;
  unsigned gps_gated = 0;
  double fused_rmse_m = 0.0;        // relative to start, against EKF2
  double baro_rmse_m = 0.0;         // barometer-only track, same
  double gps_rmse_m = 0.0;          // raw GPS fixes, same
  double fused_max_abs_m = 0.0;
  double ekf_span_m = 0.0;          // max - min of EKF2's relative altitude over the outputs
  bool ekf_z_global = false;
  double fused_minus_ekf_msl_mean_m = 0.0;  // only when ekf_z_global
  double final_baro_bias_m = 0.0;
  struct Sample {
    double t_s, fused_rel_m, baro_rel_m, ekf_rel_m;
  };
  std::vector<Sample> samples;
};

// Defaults for a short log: 0.5 s of pressure averaging, GPS reference over 1 s.
AltitudeEstimatorConfig<double> ulogReplayConfig();

UlogComparison compareWithEkf2(const ULogReader& log, const AltitudeEstimatorConfig<double>& config);

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_ULOG_ALTITUDE_COMPARE_H
