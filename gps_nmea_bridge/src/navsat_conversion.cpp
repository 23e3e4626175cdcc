#include "gps_nmea_bridge/navsat_conversion.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

namespace gps_nmea {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
// Ratio of VDOP to HDOP typical of open sky, used when a receiver sends no VDOP.
constexpr double kVdopPerHdop = 2.0;

double uere_for(const Fix& fix, const ConversionConfig& c) {
  switch (fix.quality.value_or(1)) {
    case 2:
    case 9: return c.uere_dgps_m;
    case 4: return c.uere_rtk_fixed_m;
    case 5: return c.uere_rtk_float_m;
    default: return c.uere_m;
  }
}

}  // namespace

NavStatus nav_status_of(const Fix& fix) {
  if (!fix.has_position()) return kNoFix;
  if (fix.mode && *fix.mode < 2) return kNoFix;
  if (fix.quality) {
    switch (*fix.quality) {
      case 1: case 3: return kFix;
      case 2: case 9: return kSbasFix;
      case 4: case 5: return kGbasFix;
      default: return kNoFix;  // 0, and 6-8: not a satellite fix
    }
  }
  return kFix;
}

uint16_t nav_service_of(const Fix& fix) {
  uint16_t service = 0;
  if (fix.systems & (kGps | kQzss)) service |= kServiceGps;
  if (fix.systems & kGlonass) service |= kServiceGlonass;
  if (fix.systems & kBeidou) service |= kServiceCompass;
  if (fix.systems & kGalileo) service |= kServiceGalileo;
  return service != 0 ? service : static_cast<uint16_t>(kServiceGps);
}

NavSatResult to_navsat(const Fix& fix, const ConversionConfig& config,
                       const std::optional<double>& fallback_geoid_sep_m) {
  NavSatResult r;
  r.latitude_deg = r.longitude_deg = r.altitude_m = kNaN;
  r.status = nav_status_of(fix);
  r.service = nav_service_of(fix);
  if (r.status == kNoFix) return r;  // covariance unknown, position NaN

  r.latitude_deg = *fix.lat_deg;
  r.longitude_deg = *fix.lon_deg;
  if (fix.alt_msl_m) {
    const std::optional<double> sep = fix.geoid_sep_m ? fix.geoid_sep_m : fallback_geoid_sep_m;
    r.altitude_m = *fix.alt_msl_m + sep.value_or(0.0);
    r.altitude_is_msl = !sep.has_value();
  }
  // Altitude unknown (2D fix): the vertical is, too.
  const double unknown_vertical_var = 1e6;

  if (fix.sigma_lat_m && fix.sigma_lon_m) {
    // GST: the receiver's own 1-sigma errors.
    r.covariance[0] = *fix.sigma_lon_m * *fix.sigma_lon_m;
    r.covariance[4] = *fix.sigma_lat_m * *fix.sigma_lat_m;
    if (fix.sigma_alt_m && std::isfinite(r.altitude_m)) {
      r.covariance[8] = *fix.sigma_alt_m * *fix.sigma_alt_m;
    } else {
      r.covariance[8] = unknown_vertical_var;
    }
    r.covariance_type = kCovDiagonalKnown;
    return r;
  }
  if (fix.hdop) {
    // HDOP^2 = (var_e + var_n) / UERE^2: each horizontal axis gets half.
    const double uere = uere_for(fix, config);
    const double h = *fix.hdop * uere;
    r.covariance[0] = r.covariance[4] = h * h / 2.0;
    if (!std::isfinite(r.altitude_m)) {
      r.covariance[8] = unknown_vertical_var;
    } else {
      const double v = (fix.vdop ? *fix.vdop : kVdopPerHdop * *fix.hdop) * uere;
      r.covariance[8] = v * v;
    }
    r.covariance_type = kCovApproximated;
  }
  return r;
}

std::optional<EnuVelocity> enu_velocity(const Fix& fix) {
  if (!fix.speed_mps || !fix.course_deg || nav_status_of(fix) == kNoFix) return std::nullopt;
  const double course_rad = *fix.course_deg * kPi / 180.0;
  return EnuVelocity{*fix.speed_mps * std::sin(course_rad), *fix.speed_mps * std::cos(course_rad)};
}

double enu_yaw_rad(double bearing_deg) {
  // yaw = 90 deg - bearing, wrapped into (-180, 180].
  double yaw_deg = std::fmod(90.0 - bearing_deg, 360.0);
  if (yaw_deg <= -180.0) yaw_deg += 360.0;
  if (yaw_deg > 180.0) yaw_deg -= 360.0;
  return yaw_deg * kPi / 180.0;
}

std::optional<Yaw> heading_yaw(const Fix& fix, const MotionConfig& config) {
  if (!fix.heading_deg || !std::isfinite(*fix.heading_deg)) return std::nullopt;
  return Yaw{enu_yaw_rad(*fix.heading_deg), config.heading_stddev_rad * config.heading_stddev_rad};
}

std::optional<Yaw> course_yaw(const Fix& fix, const MotionConfig& config) {
  if (!enu_velocity(fix) || !std::isfinite(*fix.course_deg) || !std::isfinite(*fix.speed_mps)) return std::nullopt;
  // Below the threshold (and at a standstill) the course is noise.
  const double speed = *fix.speed_mps;
  if (speed < config.course_min_speed_mps || speed <= 0.0) return std::nullopt;
  const double sigma_rad = std::min(config.velocity_stddev_mps / speed, kPi);
  return Yaw{enu_yaw_rad(*fix.course_deg), sigma_rad * sigma_rad};
}

std::array<double, 9> velocity_covariance_enu(const MotionConfig& config) {
  const double var = config.velocity_stddev_mps * config.velocity_stddev_mps;
  return {var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, kUnmeasuredVariance};
}

std::optional<double> unix_time_s(const Fix& fix) {
  if (!fix.date || !fix.time_s) return std::nullopt;
  std::tm tm{};
  tm.tm_year = fix.date->year - 1900;
  tm.tm_mon = fix.date->month - 1;
  tm.tm_mday = fix.date->day;
  const std::time_t midnight = timegm(&tm);  // UTC, no time zone involved
  if (midnight == static_cast<std::time_t>(-1)) return std::nullopt;
  return static_cast<double>(midnight) + *fix.time_s;
}

}  // namespace gps_nmea
