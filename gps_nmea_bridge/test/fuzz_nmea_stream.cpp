// libFuzzer target: arbitrary bytes through the whole decoding chain, in arbitrary
// chunks, with and without require_checksum, and every fix through the NavSatFix
// conversion. Besides the sanitizers it checks the invariants the node relies on: no
// NaN or infinity in a fix, coordinates in range, covariance finite and non-negative.
// Build: clang++ -fsanitize=fuzzer,address,undefined (cmake -DGPS_NMEA_FUZZ=ON with clang).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "gps_nmea_bridge/navsat_conversion.h"
#include "gps_nmea_bridge/nmea_stream.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void check_value(const std::optional<double>& v) {
  if (v) require(std::isfinite(*v));
}

void check_fix(const gps_nmea::Fix& f) {
  check_value(f.time_s);
  check_value(f.lat_deg);
  check_value(f.lon_deg);
  check_value(f.alt_msl_m);
  check_value(f.geoid_sep_m);
  check_value(f.hdop);
  check_value(f.vdop);
  check_value(f.pdop);
  check_value(f.speed_mps);
  check_value(f.course_deg);
  check_value(f.sigma_lat_m);
  check_value(f.sigma_lon_m);
  check_value(f.sigma_alt_m);
  if (f.lat_deg) require(std::fabs(*f.lat_deg) <= 90.0);
  if (f.lon_deg) require(std::fabs(*f.lon_deg) <= 180.0);
  if (f.time_s) require(*f.time_s >= 0.0 && *f.time_s < 86401.0);
  const gps_nmea::NavSatResult r = gps_nmea::to_navsat(f, gps_nmea::ConversionConfig{}, std::nullopt);
  for (double c : r.covariance) require(std::isfinite(c) && c >= 0.0);
  if (r.status != gps_nmea::kNoFix) {
    require(std::isfinite(r.latitude_deg) && std::isfinite(r.longitude_deg));
  }
  if (const auto v = gps_nmea::enu_velocity(f)) {
    require(std::isfinite(v->east_mps) && std::isfinite(v->north_mps));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* bytes = reinterpret_cast<const char*>(data);
  for (bool strict : {false, true}) {
    gps_nmea::ParserOptions options;
    options.require_checksum = strict;
    gps_nmea::NmeaStream stream(options);
    // The first byte picks a chunk size, so that split points vary too.
    const std::size_t chunk = size > 0 ? 1 + data[0] % 64 : 1;
    for (std::size_t i = 0; i < size; i += chunk) {
      const std::size_t n = i + chunk <= size ? chunk : size - i;
      stream.feed(bytes + i, n, static_cast<double>(i), check_fix);
    }
    stream.finish(check_fix);
  }
  return 0;
}
