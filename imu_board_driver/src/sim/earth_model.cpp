#include "imu_board_driver/sim/earth_model.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>

namespace imu_board {
namespace sim {

Geodesy::Geodesy(const GeoConfig& c)
    : config(c),
      local_(new GeographicLib::LocalCartesian(c.start_lat_deg, c.start_lon_deg,
                                               c.start_alt_msl_m + c.geoid_separation_m)) {}

Geodesy::~Geodesy() = default;

void Geodesy::toGeodetic(const Eigen::Vector3d& enu, double& lat, double& lon, double& h) const {
  local_->Reverse(enu.x(), enu.y(), enu.z(), lat, lon, h);
}

Eigen::Vector3d Geodesy::toEnu(double lat, double lon, double h) const {
  Eigen::Vector3d e;
  local_->Forward(lat, lon, h, e.x(), e.y(), e.z());
  return e;
}

Eigen::Vector3d magneticFieldEnuTesla(const MagneticFieldConfig& c) {
  const double d2r = M_PI / 180.0;
  double total_t = c.total_uT * 1e-6;
  double horizontal = total_t * std::cos(c.inclination_deg * d2r);
  double down = total_t * std::sin(c.inclination_deg * d2r);
  double dec = c.declination_deg * d2r;
  // east, north, up
  return {horizontal * std::sin(dec), horizontal * std::cos(dec), -down};
}

namespace {
constexpr double kT0 = 288.15;         // K, ISA sea-level temperature
constexpr double kLapse = 0.0065;      // K/m
constexpr double kExponent = 5.25588;  // g M / (R L)
}  // namespace

double isaPressurePa(double h, double p0) {
  return p0 * std::pow(1.0 - kLapse * h / kT0, kExponent);
}

double isaAltitudeM(double p, double p0) {
  return kT0 / kLapse * (1.0 - std::pow(p / p0, 1.0 / kExponent));
}

}  // namespace sim
}  // namespace imu_board
