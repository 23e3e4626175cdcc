// ulog_altitude_compare [--imu] [--mode kalman|hdop_weighted] [--csv] FILE.ulg
// Replays a PX4 ULog through the altitude core and prints the RMSE of the fused,
// barometer-only and GPS altitude against EKF2's (all relative to start).
#include <cstdio>
#include <cstring>
#include <string>

#include "baro_altitude/ulog_altitude_compare.h"

int main(int argc, char** argv) {
  using namespace baro_altitude;
  AltitudeEstimatorConfig<double> cfg = ulogReplayConfig();
  bool csv = false;
  const char* path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--imu")) {
      cfg.use_imu = true;
    } else if (!std::strcmp(argv[i], "--csv")) {
      csv = true;
    } else if (!std::strcmp(argv[i], "--mode") && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m == "kalman") cfg.mode = BlendMode::kKalman;
      else if (m == "hdop_weighted") cfg.mode = BlendMode::kHdopWeighted;
      else { std::fprintf(stderr, "unknown mode %s\n", m.c_str()); return 2; }
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: ulog_altitude_compare [--imu] [--mode kalman|hdop_weighted] [--csv] FILE.ulg\n");
      return 2;
    } else {
      path = argv[i];
    }
  }
  if (!path) {
    std::fprintf(stderr, "usage: ulog_altitude_compare [--imu] [--mode kalman|hdop_weighted] [--csv] FILE.ulg\n");
    return 2;
  }
  ULogReader log;
  if (!log.open(path)) {
    std::fprintf(stderr, "ulog_altitude_compare: %s\n", log.error().c_str());
    return 1;
  }
  const UlogComparison r = compareWithEkf2(log, cfg);
  if (!r.ok) {
    std::fprintf(stderr, "ulog_altitude_compare: %s\n", r.error.c_str());
    return 1;
  }
  if (csv) {
    std::printf("t_s,fused_rel_m,baro_rel_m,ekf2_rel_m\n");
    for (const auto& s : r.samples) std::printf("%.4f,%.4f,%.4f,%.4f\n", s.t_s, s.fused_rel_m, s.baro_rel_m, s.ekf_rel_m);
    return 0;
  }
  std::printf("log: %s\n", path);
  std::printf("mode: %s%s\n", cfg.mode == BlendMode::kKalman ? "kalman" : "hdop_weighted", cfg.use_imu ? " + IMU" : "");
  std::printf("inputs: %u barometer, %u GPS (3D fix), %u IMU; %u rejected\n", r.baro_samples, r.gps_samples,
              r.imu_samples, r.rejected_inputs);
  std::printf("outputs: %u over %.2f s; EKF2 altitude span %.3f m\n", r.outputs, r.duration_s, r.ekf_span_m);
  std::printf("RMSE against EKF2 (relative to start): fused %.3f m, barometer-only %.3f m, GPS %.3f m\n",
              r.fused_rmse_m, r.baro_rmse_m, r.gps_rmse_m);
  std::printf("fused max |error| %.3f m; GPS fixes gated %u; final barometer bias %.3f m\n", r.fused_max_abs_m,
              r.gps_gated, r.final_baro_bias_m);
  if (r.ekf_z_global) std::printf("fused MSL - EKF2 MSL (mean): %.3f m\n", r.fused_minus_ekf_msl_mean_m);
  else std::printf("EKF2 altitude is not global (ref_alt unset): MSL comparison skipped\n");
  return 0;
}
