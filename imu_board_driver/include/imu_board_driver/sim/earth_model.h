// The world around the simulated flight: WGS 84 <-> local ENU (GeographicLib), the
// Earth's magnetic field at the start point, and the international standard atmosphere.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace GeographicLib { class LocalCartesian; }

namespace imu_board {
namespace sim {

struct GeoConfig {
  double start_lat_deg = 50.0614;   // Krakow
  double start_lon_deg = 19.9366;
  double start_alt_msl_m = 220.0;   // ground level of the start point
  double geoid_separation_m = 40.0; // ellipsoid height = MSL + this
};

struct MagneticFieldConfig {
  double total_uT = 50.0;          // Krakow: about 50 uT
  double inclination_deg = 66.0;   // positive: field points down
  double declination_deg = 6.0;    // positive: magnetic north east of true north
  double chart_error_deg = 0.0;    // a chart's (a world model's) declination = the true one + this
};

struct Geodesy {
  explicit Geodesy(const GeoConfig& config);
  ~Geodesy();
  Geodesy(const Geodesy&) = delete;
  Geodesy& operator=(const Geodesy&) = delete;

  // ENU around the start point (on the ground) <-> latitude, longitude, ellipsoidal height.
  void toGeodetic(const Eigen::Vector3d& enu_m, double& lat_deg, double& lon_deg,
                  double& h_ellipsoid_m) const;
  Eigen::Vector3d toEnu(double lat_deg, double lon_deg, double h_ellipsoid_m) const;
  double mslFromEllipsoid(double h_m) const { return h_m - config.geoid_separation_m; }

  GeoConfig config;

 private:
  std::unique_ptr<GeographicLib::LocalCartesian> local_;
};

// Earth field in ENU, tesla.
Eigen::Vector3d magneticFieldEnuTesla(const MagneticFieldConfig& config);

// ISA troposphere: static pressure at an MSL altitude for a sea-level pressure (Pa).
double isaPressurePa(double altitude_msl_m, double sea_level_pa = 101325.0);
// Its inverse: MSL altitude of a pressure.
double isaAltitudeM(double pressure_pa, double sea_level_pa = 101325.0);

}  // namespace sim
}  // namespace imu_board
