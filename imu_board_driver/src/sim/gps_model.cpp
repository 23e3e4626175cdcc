#include "imu_board_driver/sim/gps_model.h"

#include <algorithm>
#include <cmath>

namespace imu_board {
namespace sim {
namespace {
double gauss(std::mt19937_64& rng) {
  std::normal_distribution<double> d(0.0, 1.0);
  return d(rng);
}
}  // namespace

GpsModel::GpsModel(const GpsModelConfig& c, const Geodesy& geodesy, uint64_t seed, double flight_duration_s)
    : config_(c), geodesy_(geodesy), rng_(seed * 0x9E3779B97F4A7C15ull + 0x6006) {
  outage_start_s_ = c.outage_start_s < 0.0 ? 0.5 * flight_duration_s : c.outage_start_s;
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
  hdop_phase_[0] = phase(rng_);
  hdop_phase_[1] = phase(rng_);
  // A fixed sky: 12 satellites, elevation and azimuth from the seed.
  std::uniform_int_distribution<int> elev(8, 85), azim(0, 359);
  const int prns[12] = {2, 5, 6, 9, 12, 14, 17, 19, 22, 25, 28, 31};
  for (int i = 0; i < 12; ++i) sats_[i] = {prns[i], elev(rng_), azim(rng_), 0, false};
  std::sort(sats_, sats_ + 12, [](const SatelliteInView& a, const SatelliteInView& b) {
    return a.elevation_deg > b.elevation_deg;
  });
}

bool GpsModel::inOutage(double t) const {
  return config_.outage_duration_s > 0.0 && t >= outage_start_s_ && t < outage_start_s_ + config_.outage_duration_s;
}

double GpsModel::hdopAt(double t) const {
  if (config_.hdop_burst_start_s >= 0.0 && t >= config_.hdop_burst_start_s &&
      t < config_.hdop_burst_start_s + config_.hdop_burst_duration_s)
    return config_.hdop_burst_value;
  // slow wander between the bounds (periods of about 1.5 and 4 minutes)
  double u = 0.5 + 0.3 * std::sin(2.0 * M_PI * t / 97.0 + hdop_phase_[0]) +
             0.2 * std::sin(2.0 * M_PI * t / 241.0 + hdop_phase_[1]);
  return config_.hdop_min + (config_.hdop_max - config_.hdop_min) * std::min(1.0, std::max(0.0, u));
}

GpsFix GpsModel::fix(const VehicleState& s, double t_board_s, double t_flight_s) {
  GpsFix f;
  f.utc_s = config_.start_utc_s + std::round(t_board_s * config_.rate_hz) / config_.rate_hz;
  f.geoid_separation_m = geodesy_.config.geoid_separation_m;
  f.sats = sats_;
  f.sats_in_view = 12;

  // Noise processes advance every epoch, also during an outage.
  const double dt = 1.0 / config_.rate_hz;
  const double phi = std::exp(-dt / config_.walk_tau_s);
  for (int i = 0; i < 3; ++i)
    walk_[i] = first_ ? gauss(rng_) : phi * walk_[i] + std::sqrt(1.0 - phi * phi) * gauss(rng_);
  first_ = false;
  Eigen::Vector3d white(gauss(rng_), gauss(rng_), gauss(rng_));
  Eigen::Vector3d vel_noise(gauss(rng_), gauss(rng_), gauss(rng_));
  std::uniform_int_distribution<int> snr_jitter(-2, 2);
  int snr_noise[12];
  for (int i = 0; i < 12; ++i) snr_noise[i] = snr_jitter(rng_);

  const double hdop = hdopAt(t_flight_s);
  const bool outage = inOutage(t_flight_s);
  // satellites used: more when HDOP is low
  int used = outage ? 0 : std::max(4, std::min(12, static_cast<int>(std::lround(14.0 - 3.5 * hdop))));
  for (int i = 0; i < 12; ++i) {
    sats_[i].used = i < used;
    sats_[i].snr_dbhz = outage ? 0 : std::max(15, std::min(50, 25 + sats_[i].elevation_deg / 4 + snr_noise[i] - (i >= used ? 8 : 0)));
  }
  if (outage) {
    f.valid = false;
    f.satellites_used = 0;
    return f;
  }
  f.valid = true;
  f.hdop = hdop;
  f.vdop = hdop * config_.vertical_factor;
  f.pdop = std::sqrt(f.hdop * f.hdop + f.vdop * f.vdop);
  f.satellites_used = used;

  Eigen::Vector3d err;
  for (int i = 0; i < 3; ++i) {
    double k = hdop * (i == 2 ? config_.vertical_factor : 1.0);
    err[i] = k * (config_.white_sigma_m_per_hdop * white[i] + config_.walk_sigma_m_per_hdop * walk_[i]);
  }
  last_error_ = err;
  double lat, lon, h;
  geodesy_.toGeodetic(s.position_enu_m + err, lat, lon, h);
  f.lat_deg = lat;
  f.lon_deg = lon;
  f.alt_msl_m = geodesy_.mslFromEllipsoid(h);
  Eigen::Vector3d v = s.velocity_enu_mps + config_.velocity_sigma_mps * vel_noise;
  f.speed_mps = std::hypot(v.x(), v.y());
  double course = std::atan2(v.x(), v.y()) * 180.0 / M_PI;
  f.course_deg = course < 0 ? course + 360.0 : course;
  return f;
}

}  // namespace sim
}  // namespace imu_board
