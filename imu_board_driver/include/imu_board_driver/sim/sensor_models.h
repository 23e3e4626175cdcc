// Models of the board's sensors producing raw counts in the board's axes, as the
// firmware sends them (board-protocol.md section 4): ADXL345, ITG-3200, HMC5883L,
// BMP085. Each has a bias/offset and a scale error (the magnetometer hard and soft
// iron) drawn from the board's unit number, fixed for that unit like a real board's,
// and noise drawn from the run's seed, fresh every run; the true parameters are kept
// (TruthCalibration) so calibration code can be checked.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <ostream>
#include <random>
#include <string>

#include "imu_board_driver/sim/earth_model.h"
#include "imu_board_driver/sim/flight_trajectory.h"

namespace imu_board {
namespace sim {

// Datasheet scales (same values as the driver's defaults in calibration.h).
constexpr double kAccelMps2PerCount = 0.0039 * kGravityMps2;     // ADXL345 full resolution
constexpr double kGyroRadpsPerCount = (M_PI / 180.0) / 14.375;    // ITG-3200
constexpr double kMagTeslaPerCount = 1e-4 / 1090.0;               // HMC5883L gain 1

struct AccelModelConfig {
  double noise_mg = 4.0;            // white, rms per sample
  double bias_max_mg = 40.0;        // per-axis bias drawn uniformly in +-this
  double scale_error_max = 0.01;    // per-axis scale error drawn in +-this
  Eigen::Vector3d lever_arm_m{0.005, 0.003, 0.0};  // accelerometer seen from the gyro / body origin
  double range_g = 16.0;            // clip
  double cross_axis_max = 0.0;      // misalignment: off-diagonal sensitivities drawn in +-this
};

struct GyroModelConfig {
  double noise_density_dps_rthz = 0.03;  // sigma per sample = density * sqrt(rate)
  double bias_max_dps = 1.0;             // initial per-axis bias in +-this
  double bias_walk_dps_rts = 0.004;      // bias random walk, deg/s per sqrt(s)
  double scale_error_max = 0.01;
  double range_dps = 2000.0;             // clip
  double cross_axis_max = 0.0;           // misalignment: off-diagonal sensitivities drawn in +-this
  double bias_temp_coeff_max_dps_per_degc = 0.0;  // bias change per degC of board temperature, drawn in +-this
};

struct MagModelConfig {
  MagneticFieldConfig field;
  double hard_iron_max_mgauss = 120.0;  // per-axis offset in +-this
  double soft_iron_max = 0.05;          // symmetric distortion I + E, |E_ij| <= this
  double noise_mgauss = 2.0;
  double rate_hz = 75.0;
};

struct BaroModelConfig {
  double noise_pa = 3.0;
  double rate_hz = 30.0;
  double sea_level_pa = 101325.0;          // true QNH at start
  double weather_drift_pa_per_s = 0.0;     // true pressure change (e.g. -100 Pa / 600 s)
  double start_temperature_degc = 20.0;    // sensor temperature at power-on
  double warmup_degc = 5.0;                // heats up by this much ...
  double warmup_tau_s = 60.0;              // ... with this time constant
  double temperature_coeff_pa_per_degc = 3.0;  // sensor error: +k * (T - T_ref)
  // T_ref: the start temperature of the run (true), or this unit's own reference (false).
  bool error_from_start_temperature = true;
  double error_reference_degc = 25.0;
  double temperature_noise_degc = 0.05;
};

struct SensorSuiteConfig {
  AccelModelConfig accel;
  GyroModelConfig gyro;
  MagModelConfig mag;
  BaroModelConfig baro;
  // Board axes from body (FLU) axes: v_board = board_from_body * v_body. Identity by default.
  Eigen::Matrix3d board_from_body = Eigen::Matrix3d::Identity();
};

// The parameters the sensors really have, in the driver's calibration model
// (calibration.h): si = soft_iron * (gain .* (raw - offset_counts)) * scale.
struct TruthCalibration {
  Eigen::Vector3d accel_offset_counts, accel_gain;
  Eigen::Vector3d gyro_offset_counts, gyro_gain;   // gyro offset at power-on (it walks)
  Eigen::Vector3d mag_offset_counts;               // hard iron
  Eigen::Matrix3d mag_soft_iron;                   // correction = inverse of the distortion
  Eigen::Matrix3d mag_distortion;                  // what the sensor applies
  double baro_temperature_coeff_pa_per_degc = 0.0;
  double baro_reference_temperature_degc = 20.0;
  Eigen::Vector3d mag_field_enu_tesla;
  Eigen::Vector3d accel_lever_arm_m;
  // What the driver's calibration model cannot hold (truth: block only).
  Eigen::Matrix3d accel_misalignment = Eigen::Matrix3d::Identity();  // raw ~ misalignment * f
  Eigen::Matrix3d gyro_misalignment = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gyro_bias_temp_coeff_dps_per_degc = Eigen::Vector3d::Zero();
  Eigen::Matrix3d board_from_body = Eigen::Matrix3d::Identity();     // mounting
  std::string axes[3] = {"x", "y", "z"};  // driver axis map: imu_link from sensor axes

  // YAML in the driver's schema (calibration.h) plus a `truth:` block with the rest.
  void writeYaml(std::ostream& out) const;
};

struct RawImuCounts {
  int32_t ax, ay, az, gx, gy, gz;
};
struct RawMagCounts {
  int32_t mx, my, mz;
};
struct RawBaro {
  int32_t p_pa;
  int32_t t_decidegc;
};

// True (noise-free, error-free) values in the board's axes.
struct SensorTruth {
  Eigen::Vector3d accel_mps2;  // specific force at the accelerometer
  Eigen::Vector3d gyro_radps;
  Eigen::Vector3d mag_tesla;
  double pressure_pa;
  double temperature_degc;
};

class SensorSuite {
 public:
  // unit: which hardware unit (seeds the error parameters: biases, scale errors, hard and
  // soft iron, the gyro's power-on bias); seed: this run (seeds the noise and the gyro
  // bias walk). Unit N draws the parameters the single seed N drew before the two were
  // separated, so config/virtual_board_calibration.yaml (unit 1) stayed valid.
  SensorSuite(const SensorSuiteConfig& config, uint64_t unit, uint64_t seed);

  const TruthCalibration& truthCalibration() const { return truth_; }
  const SensorSuiteConfig& config() const { return config_; }

  // True values for a state at board time t (temperature and weather depend on t).
  SensorTruth truth(const VehicleState& s, double altitude_msl_m, double t_s) const;
  // Noisy counts. imu() also advances the gyro bias walk by dt_s.
  RawImuCounts imu(const SensorTruth& truth, double dt_s, double rate_hz);
  // Board temperature at board time t (the barometer's warm-up; the gyro bias follows it).
  double temperatureDegc(double t_s) const;
  RawMagCounts mag(const SensorTruth& truth);
  RawBaro baro(const SensorTruth& truth);
  Eigen::Vector3d gyroBiasCounts() const { return gyro_bias_counts_; }

 private:
  SensorSuiteConfig config_;
  TruthCalibration truth_;
  Eigen::Vector3d accel_bias_counts_, accel_scale_;
  Eigen::Vector3d gyro_bias_counts_, gyro_scale_;
  Eigen::Matrix3d accel_misalignment_, gyro_misalignment_;
  Eigen::Vector3d gyro_temp_coeff_counts_;  // per degC above the start temperature
  Eigen::Vector3d mag_hard_iron_tesla_;
  Eigen::Matrix3d mag_distortion_;
  std::mt19937_64 rng_accel_, rng_gyro_, rng_mag_, rng_baro_;
  std::normal_distribution<double> normal_;
};

}  // namespace sim
}  // namespace imu_board
