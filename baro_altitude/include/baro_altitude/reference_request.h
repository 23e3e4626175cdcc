// A re-reference of the barometer before take-off (the node's ~set_reference): the
// mode and value asked for, whether they can be honoured, and the reference
// configuration they give. Portable like the rest of the core: no heap, and a
// refusal is a constant message.
#ifndef BARO_ALTITUDE_REFERENCE_REQUEST_H
#define BARO_ALTITUDE_REFERENCE_REQUEST_H

#include "baro_altitude/baro_reference.h"
#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

// What an airfield can be (the Dead Sea shore to the highest strips) and what a QNH
// has ever been (870 hPa in a typhoon, 1084 hPa in a Siberian high).
constexpr double kMinKnownAltitudeM = -500.0;
constexpr double kMaxKnownAltitudeM = 9000.0;
constexpr double kMinQnhPa = 87000.0;
constexpr double kMaxQnhPa = 108500.0;

// "known_altitude" | "qnh" | "gps"; false for anything else.
inline bool parseReferenceMode(const char* name, ReferenceMode& mode) {
  const auto is = [name](const char* s) {
    const char* a = name;
    while (*a && *a == *s) ++a, ++s;
    return *a == '\0' && *s == '\0';
  };
  if (is("known_altitude")) mode = ReferenceMode::kKnownAltitude;
  else if (is("qnh")) mode = ReferenceMode::kQnh;
  else if (is("gps")) mode = ReferenceMode::kGps;
  else return false;
  return true;
}

// nullptr when the request can be honoured, else why not. `gps_usable`: a fix with an
// MSL altitude arrived recently; `gps_good_enough`: its vertical sigma is within the
// reference's gps_reference_max_stddev_m (only asked in kGps).
template <typename Scalar>
const char* checkReferenceRequest(ReferenceMode mode, Scalar value, bool gps_usable, bool gps_good_enough) {
  switch (mode) {
    case ReferenceMode::kKnownAltitude:
      if (!isFinite(value)) return "known altitude is NaN or infinite";
      if (value < Scalar(kMinKnownAltitudeM) || value > Scalar(kMaxKnownAltitudeM))
        return "known altitude outside -500..9000 m MSL";
      return nullptr;
    case ReferenceMode::kQnh:
      if (!isFinite(value)) return "QNH is NaN or infinite";
      if (value < Scalar(kMinQnhPa) || value > Scalar(kMaxQnhPa))
        return "QNH outside 87000..108500 Pa (give it in Pa, not hPa)";
      return nullptr;
    case ReferenceMode::kGps:
      if (!gps_usable) return "no GPS fix with an MSL altitude recently (no fix, 2D fix, or no geoid separation)";
      if (!gps_good_enough) return "the GPS's vertical sigma is above ~gps_reference_max_stddev_m";
      return nullptr;
  }
  return "unknown reference mode";
}

// The reference configuration with the request applied (the value unused in kGps).
template <typename Scalar>
BaroReferenceConfig<Scalar> withReference(BaroReferenceConfig<Scalar> c, ReferenceMode mode, Scalar value) {
  c.mode = mode;
  if (mode == ReferenceMode::kKnownAltitude) c.reference_altitude_m = value;
  if (mode == ReferenceMode::kQnh) c.qnh_pa = value;
  return c;
}

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_REFERENCE_REQUEST_H
