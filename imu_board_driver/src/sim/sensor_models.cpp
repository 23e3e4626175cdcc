#include "imu_board_driver/sim/sensor_models.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iomanip>

namespace imu_board {
namespace sim {
namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double uniform(std::mt19937_64& rng, double max_abs) {
  std::uniform_real_distribution<double> d(-max_abs, max_abs);
  return d(rng);
}

double gauss(std::mt19937_64& rng) {
  std::normal_distribution<double> d(0.0, 1.0);
  return d(rng);
}

int32_t clampRound(double v, double limit) {
  double r = std::nearbyint(v);
  return static_cast<int32_t>(std::max(-limit, std::min(limit, r)));
}

void writeVec(std::ostream& out, const Eigen::Vector3d& v) {
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
}
void writeMat(std::ostream& out, const Eigen::Matrix3d& m) {
  out << "[";
  for (int i = 0; i < 9; ++i) out << (i ? ", " : "") << m(i / 3, i % 3);
  out << "]";
}

}  // namespace

void TruthCalibration::writeYaml(std::ostream& out) const {
  auto old_precision = out.precision();
  out << std::setprecision(12);
  out << "# True parameters of the virtual board's sensors, in the driver's calibration\n"
         "# model si = soft_iron * (gain .* (raw - offset_counts)) * scale (calibration.h).\n";
  out << "calibration:\n";
  out << "  accel: {scale_mps2_per_count: " << kAccelMps2PerCount << ", offset_counts: ";
  writeVec(out, accel_offset_counts);
  out << ", gain: ";
  writeVec(out, accel_gain);
  out << ", axes: [" << axes[0] << ", " << axes[1] << ", " << axes[2] << "]}\n";
  out << "  gyro: {scale_radps_per_count: " << kGyroRadpsPerCount << ", offset_counts: ";
  writeVec(out, gyro_offset_counts);
  out << ", gain: ";
  writeVec(out, gyro_gain);
  out << ", axes: [" << axes[0] << ", " << axes[1] << ", " << axes[2] << "]}\n";
  out << "  mag: {scale_tesla_per_count: " << kMagTeslaPerCount << ", offset_counts: ";
  writeVec(out, mag_offset_counts);
  out << ", gain: [1, 1, 1], soft_iron: ";
  writeMat(out, mag_soft_iron);
  out << ", axes: [" << axes[0] << ", " << axes[1] << ", " << axes[2] << "]}\n";
  out << "  baro: {temperature_coefficient_pa_per_degc: " << baro_temperature_coeff_pa_per_degc
      << ", reference_temperature_degc: " << baro_reference_temperature_degc << "}\n";
  out << "truth:\n";
  out << "  mag_distortion: ";
  writeMat(out, mag_distortion);
  out << "\n  mag_field_enu_tesla: ";
  writeVec(out, mag_field_enu_tesla);
  out << "\n  accel_lever_arm_m: ";
  writeVec(out, accel_lever_arm_m);
  out << "\n  accel_misalignment: ";
  writeMat(out, accel_misalignment);
  out << "\n  gyro_misalignment: ";
  writeMat(out, gyro_misalignment);
  out << "\n  gyro_bias_temp_coeff_dps_per_degc: ";
  writeVec(out, gyro_bias_temp_coeff_dps_per_degc);
  out << "\n  board_from_body: ";
  writeMat(out, board_from_body);
  out << "\n  gyro_offset_note: \"gyro offset_counts is the bias at power-on; it then walks\"\n";
  out.precision(old_precision);
}

SensorSuite::SensorSuite(const SensorSuiteConfig& c, uint64_t unit, uint64_t seed) : config_(c) {
  // The unit's errors come from their own stream, the run's noise from four others: a new
  // seed changes the noise only, a new unit the errors only.
  std::mt19937_64 rng_params(splitmix64(unit ^ 0x1001));
  rng_accel_.seed(splitmix64(seed ^ 0x2002));
  rng_gyro_.seed(splitmix64(seed ^ 0x3003));
  rng_mag_.seed(splitmix64(seed ^ 0x4004));
  rng_baro_.seed(splitmix64(seed ^ 0x5005));

  for (int i = 0; i < 3; ++i) {
    accel_bias_counts_[i] = uniform(rng_params, c.accel.bias_max_mg) / 3.9;
    accel_scale_[i] = 1.0 + uniform(rng_params, c.accel.scale_error_max);
    gyro_bias_counts_[i] = uniform(rng_params, c.gyro.bias_max_dps) * 14.375;
    gyro_scale_[i] = 1.0 + uniform(rng_params, c.gyro.scale_error_max);
    mag_hard_iron_tesla_[i] = uniform(rng_params, c.mag.hard_iron_max_mgauss) * 1e-7;
  }
  // Misalignment and the gyro's temperature coefficient from a stream of their own, so that
  // with their ranges at 0 every unit keeps the errors it had without them.
  std::mt19937_64 rng_hidden(splitmix64(unit ^ 0x7007));
  accel_misalignment_ = gyro_misalignment_ = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      accel_misalignment_(i, j) = uniform(rng_hidden, c.accel.cross_axis_max);
      gyro_misalignment_(i, j) = uniform(rng_hidden, c.gyro.cross_axis_max);
    }
  for (int i = 0; i < 3; ++i)
    gyro_temp_coeff_counts_[i] = uniform(rng_hidden, c.gyro.bias_temp_coeff_max_dps_per_degc) * 14.375;
  mag_distortion_ = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      double e = uniform(rng_params, c.mag.soft_iron_max);
      mag_distortion_(i, j) += e;
      if (i != j) mag_distortion_(j, i) += e;
    }

  truth_.accel_offset_counts = accel_bias_counts_;
  truth_.accel_gain = accel_scale_.cwiseInverse();
  truth_.gyro_offset_counts = gyro_bias_counts_;
  truth_.gyro_gain = gyro_scale_.cwiseInverse();
  truth_.mag_offset_counts = mag_hard_iron_tesla_ / kMagTeslaPerCount;
  truth_.mag_distortion = mag_distortion_;
  truth_.mag_soft_iron = mag_distortion_.inverse();
  truth_.baro_temperature_coeff_pa_per_degc = c.baro.temperature_coeff_pa_per_degc;
  truth_.baro_reference_temperature_degc =
      c.baro.error_from_start_temperature ? c.baro.start_temperature_degc : c.baro.error_reference_degc;
  truth_.accel_misalignment = accel_misalignment_;
  truth_.gyro_misalignment = gyro_misalignment_;
  truth_.gyro_bias_temp_coeff_dps_per_degc = gyro_temp_coeff_counts_ / 14.375;
  truth_.board_from_body = c.board_from_body;
  truth_.mag_field_enu_tesla = magneticFieldEnuTesla(c.mag.field);
  truth_.accel_lever_arm_m = c.accel.lever_arm_m;
  // Axis names for the driver: body axis i = sign * board axis j (body = M^T board).
  Eigen::Matrix3d body_from_board = c.board_from_body.transpose();
  for (int i = 0; i < 3; ++i) {
    int j = 0;
    for (int k = 1; k < 3; ++k)
      if (std::fabs(body_from_board(i, k)) > std::fabs(body_from_board(i, j))) j = k;
    truth_.axes[i] = std::string(body_from_board(i, j) < 0 ? "-" : "") + "xyz"[j];
  }
}

double SensorSuite::temperatureDegc(double t_s) const {
  const BaroModelConfig& b = config_.baro;
  return b.start_temperature_degc + b.warmup_degc * (1.0 - std::exp(-std::max(0.0, t_s) / b.warmup_tau_s));
}

SensorTruth SensorSuite::truth(const VehicleState& s, double altitude_msl_m, double t_s) const {
  SensorTruth out;
  const Eigen::Matrix3d& m = config_.board_from_body;
  const Eigen::Vector3d& w = s.omega_body_radps;
  const Eigen::Vector3d& r = config_.accel.lever_arm_m;
  Eigen::Vector3d f = s.specificForceBody() + w.cross(w.cross(r)) + s.omega_dot_body_radps2.cross(r);
  out.accel_mps2 = m * f;
  out.gyro_radps = m * w;
  out.mag_tesla = m * (s.q_body_to_enu.conjugate() * truth_.mag_field_enu_tesla);
  double p0 = config_.baro.sea_level_pa + config_.baro.weather_drift_pa_per_s * t_s;
  out.pressure_pa = isaPressurePa(altitude_msl_m, p0);
  out.temperature_degc = temperatureDegc(t_s);
  return out;
}

RawImuCounts SensorSuite::imu(const SensorTruth& tr, double dt_s, double rate_hz) {
  const AccelModelConfig& a = config_.accel;
  const GyroModelConfig& g = config_.gyro;
  // full resolution keeps 3.9 mg/LSB; the 13-bit output caps at +-4096 counts (16 g)
  const double accel_limit = std::min(4096.0, std::floor(a.range_g / 0.0039));
  const double gyro_limit = g.range_dps * 14.375;
  const double accel_sigma = a.noise_mg / 3.9;
  const double gyro_sigma = g.noise_density_dps_rthz * std::sqrt(rate_hz) * 14.375;
  const double walk = g.bias_walk_dps_rts * 14.375 * std::sqrt(std::max(0.0, dt_s));
  // cross-axis sensitivity acts on the true vector before each axis' scale and bias
  const Eigen::Vector3d f = accel_misalignment_ * tr.accel_mps2;
  const Eigen::Vector3d w = gyro_misalignment_ * tr.gyro_radps;
  const double warm_degc = tr.temperature_degc - config_.baro.start_temperature_degc;
  int32_t acc[3], gyr[3];
  for (int i = 0; i < 3; ++i) {
    double ca = f[i] / kAccelMps2PerCount * accel_scale_[i] + accel_bias_counts_[i] +
                accel_sigma * gauss(rng_accel_);
    acc[i] = clampRound(ca, accel_limit);
    gyro_bias_counts_[i] += walk * gauss(rng_gyro_);
    double cg = w[i] / kGyroRadpsPerCount * gyro_scale_[i] + gyro_bias_counts_[i] +
                gyro_temp_coeff_counts_[i] * warm_degc + gyro_sigma * gauss(rng_gyro_);
    gyr[i] = clampRound(cg, gyro_limit);
  }
  return {acc[0], acc[1], acc[2], gyr[0], gyr[1], gyr[2]};
}

RawMagCounts SensorSuite::mag(const SensorTruth& tr) {
  const double sigma_t = config_.mag.noise_mgauss * 1e-7;
  Eigen::Vector3d b = mag_distortion_ * tr.mag_tesla + mag_hard_iron_tesla_;
  int32_t out[3];
  for (int i = 0; i < 3; ++i) {
    double c = std::nearbyint((b[i] + sigma_t * gauss(rng_mag_)) / kMagTeslaPerCount);
    // HMC5883L: a reading outside -2048..2047 is reported as -4096 (overflow).
    out[i] = (c < -2048.0 || c > 2047.0) ? -4096 : static_cast<int32_t>(c);
  }
  return {out[0], out[1], out[2]};
}

RawBaro SensorSuite::baro(const SensorTruth& tr) {
  const BaroModelConfig& b = config_.baro;
  const double t_ref = b.error_from_start_temperature ? b.start_temperature_degc : b.error_reference_degc;
  double err = b.temperature_coeff_pa_per_degc * (tr.temperature_degc - t_ref);
  double p = tr.pressure_pa + err + b.noise_pa * gauss(rng_baro_);
  double t = tr.temperature_degc + b.temperature_noise_degc * gauss(rng_baro_);
  return {static_cast<int32_t>(std::nearbyint(p)), static_cast<int32_t>(std::nearbyint(t * 10.0))};
}

}  // namespace sim
}  // namespace imu_board
