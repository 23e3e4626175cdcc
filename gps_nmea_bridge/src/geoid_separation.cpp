#include "gps_nmea_bridge/geoid_separation.h"

#include <cmath>

namespace gps_nmea {

const char* to_string(GeoidSource s) {
  switch (s) {
    case GeoidSource::kReceiver: return "receiver";
    case GeoidSource::kModel: return "geoid model";
    default: return "none";
  }
}

GeoidSeparation GeoidSeparationTracker::update(const Fix& fix) {
  GeoidSeparation out;
  // The receiver's own value, this epoch's or its last one.
  if (fix.geoid_sep_m && std::isfinite(*fix.geoid_sep_m)) last_receiver_m_ = fix.geoid_sep_m;
  if (last_receiver_m_) {
    out.separation_m = last_receiver_m_;
    out.source = GeoidSource::kReceiver;
    return out;
  }
  // The model at the fix, when one is installed.
  if (model_ && fix.has_position()) {
    const std::optional<double> n = model_(*fix.lat_deg, *fix.lon_deg);
    if (n && std::isfinite(*n)) {
      out.separation_m = n;
      out.source = GeoidSource::kModel;
    }
  }
  return out;
}

}  // namespace gps_nmea
