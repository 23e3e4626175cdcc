// WGS 84 <-> local ENU (the `map` frame) around a datum, with GeographicLib's
// LocalCartesian (exact geodetic conversion, no flat-earth approximation).
#pragma once

#include "imu_fusion/navigation/nav_types.h"

#include <memory>

namespace GeographicLib {
class LocalCartesian;
}

namespace imu_fusion {
namespace navigation {

class LocalDatum {
 public:
  LocalDatum();
  ~LocalDatum();
  LocalDatum(const LocalDatum&);
  LocalDatum& operator=(const LocalDatum&);

  /// Returns false (and stays unset) for a non-finite or out-of-range origin.
  bool set(double latitude_deg, double longitude_deg, double altitude_m);
  void clear();
  bool isSet() const { return set_; }

  Vec3 toEnu(double latitude_deg, double longitude_deg, double altitude_m) const;
  void toGeodetic(const Vec3& enu_m, double* latitude_deg, double* longitude_deg, double* altitude_m) const;

  /// Rotation taking vectors in `other`'s ENU axes into this datum's ENU axes.
  Mat3 rotationFrom(const LocalDatum& other) const;

  double latitudeDeg() const { return lat_deg_; }
  double longitudeDeg() const { return lon_deg_; }
  double altitudeM() const { return alt_m_; }

  /// Normal gravity magnitude of the WGS 84 ellipsoid at the datum (m/s^2).
  double normalGravityMps2() const;

 private:
  std::unique_ptr<GeographicLib::LocalCartesian> lc_;
  bool set_ = false;
  double lat_deg_ = 0.0, lon_deg_ = 0.0, alt_m_ = 0.0;
};

}  // namespace navigation
}  // namespace imu_fusion
