#include "gps_nmea_bridge/fix_json.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace gps_nmea {
namespace {

void append_key(std::string* out, const char* key) {
  if (out->size() > 1) out->push_back(',');
  out->push_back('"');
  out->append(key);
  out->append("\":");
}

void append_number(std::string* out, const char* key, const std::optional<double>& v) {
  append_key(out, key);
  if (!v || !std::isfinite(*v)) {
    out->append("null");
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, *v);  // shortest round-trip form
  out->append(buf, r.ptr);
}

void append_int(std::string* out, const char* key, const std::optional<int>& v) {
  append_key(out, key);
  if (!v) {
    out->append("null");
    return;
  }
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, *v);
  out->append(buf, r.ptr);
}

void append_string(std::string* out, const char* key, const std::string& v) {
  append_key(out, key);
  if (v.empty()) {
    out->append("null");
    return;
  }
  out->push_back('"');
  out->append(v);  // only digits and punctuation: nothing to escape
  out->push_back('"');
}

}  // namespace

std::string time_of_day_text(const Fix& fix) {
  if (!fix.time_s) return {};
  const long long ms = std::llround(*fix.time_s * 1000.0);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld.%03lld", ms / 3600000, ms / 60000 % 60,
                ms / 1000 % 60, ms % 1000);
  return buf;
}

std::string iso8601_utc(const Fix& fix) {
  if (!fix.time_s || !fix.date) return {};
  char buf[48];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%sZ", fix.date->year, fix.date->month,
                fix.date->day, time_of_day_text(fix).c_str());
  return buf;
}

std::string fix_to_json(const Fix& fix) {
  std::string out = "{";
  append_string(&out, "time", iso8601_utc(fix));
  append_number(&out, "lat", fix.lat_deg);
  append_number(&out, "lon", fix.lon_deg);
  append_number(&out, "alt_msl", fix.alt_msl_m);
  append_number(&out, "alt_ellipsoid", fix.alt_ellipsoid_m());
  append_number(&out, "geoid_sep", fix.geoid_sep_m);
  append_number(&out, "hdop", fix.hdop);
  append_number(&out, "vdop", fix.vdop);
  append_number(&out, "pdop", fix.pdop);
  append_int(&out, "quality", fix.quality);
  append_int(&out, "mode", fix.mode);
  append_int(&out, "sats_used", fix.sats_used);
  append_number(&out, "speed_mps", fix.speed_mps);
  append_number(&out, "course_deg", fix.course_deg);
  // Beyond the required keys: what is known even before the receiver has a date, and
  // the GST error estimates.
  append_string(&out, "time_of_day", time_of_day_text(fix));
  append_number(&out, "sigma_lat_m", fix.sigma_lat_m);
  append_number(&out, "sigma_lon_m", fix.sigma_lon_m);
  append_number(&out, "sigma_alt_m", fix.sigma_alt_m);
  out.push_back('}');
  return out;
}

}  // namespace gps_nmea
