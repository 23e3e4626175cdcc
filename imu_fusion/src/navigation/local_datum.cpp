#include "imu_fusion/navigation/local_datum.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/NormalGravity.hpp>

#include <cmath>
#include <vector>

namespace imu_fusion {
namespace navigation {

LocalDatum::LocalDatum() : lc_(new GeographicLib::LocalCartesian()) {}
LocalDatum::~LocalDatum() = default;
LocalDatum::LocalDatum(const LocalDatum& o)
    : lc_(new GeographicLib::LocalCartesian(*o.lc_)), set_(o.set_), lat_deg_(o.lat_deg_),
      lon_deg_(o.lon_deg_), alt_m_(o.alt_m_) {}
LocalDatum& LocalDatum::operator=(const LocalDatum& o) {
  if (this != &o) {
    *lc_ = *o.lc_;
    set_ = o.set_;
    lat_deg_ = o.lat_deg_;
    lon_deg_ = o.lon_deg_;
    alt_m_ = o.alt_m_;
  }
  return *this;
}

bool LocalDatum::set(double lat, double lon, double alt) {
  if (!std::isfinite(lat) || !std::isfinite(lon) || !std::isfinite(alt) || std::fabs(lat) > 90.0 ||
      std::fabs(lon) > 360.0 || std::fabs(alt) > 1.0e5) {
    return false;
  }
  lc_->Reset(lat, lon, alt);
  lat_deg_ = lat;
  lon_deg_ = lon;
  alt_m_ = alt;
  set_ = true;
  return true;
}

void LocalDatum::clear() { set_ = false; }

Vec3 LocalDatum::toEnu(double lat, double lon, double alt) const {
  Vec3 e;
  lc_->Forward(lat, lon, alt, e.x(), e.y(), e.z());
  return e;
}

void LocalDatum::toGeodetic(const Vec3& enu, double* lat, double* lon, double* alt) const {
  lc_->Reverse(enu.x(), enu.y(), enu.z(), *lat, *lon, *alt);
}

Mat3 LocalDatum::rotationFrom(const LocalDatum& other) const {
  // GeographicLib's M turns ENU components at a point into this frame's components.
  std::vector<double> m(9);
  double x = 0.0, y = 0.0, z = 0.0;
  lc_->Forward(other.lat_deg_, other.lon_deg_, other.alt_m_, x, y, z, m);
  Mat3 r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

double LocalDatum::normalGravityMps2() const {
  const GeographicLib::NormalGravity& g = GeographicLib::NormalGravity::WGS84();
  // SurfaceGravity: magnitude on the ellipsoid; the free-air gradient corrects height.
  return g.SurfaceGravity(lat_deg_) - 3.086e-6 * alt_m_;
}

}  // namespace navigation
}  // namespace imu_fusion
