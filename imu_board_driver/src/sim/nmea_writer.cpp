#include "imu_board_driver/sim/nmea_writer.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>

namespace imu_board {
namespace sim {
namespace {

constexpr double kKnotsPerMps = 3600.0 / 1852.0;

// Appends "*hh" to "$..." in out[0..len) and returns the total length, 0 on overflow.
size_t finish(char* out, size_t cap, int len) {
  if (len <= 0 || static_cast<size_t>(len) + 4 > cap) return 0;
  uint8_t cs = nmeaChecksum(out + 1, static_cast<size_t>(len) - 1);
  int n = std::snprintf(out + len, cap - len, "*%02X", cs);
  return n == 3 ? static_cast<size_t>(len) + 3 : 0;
}

// hhmmss.sss and ddmmyy of a UTC time.
void utcParts(double utc_s, char* hms, size_t hms_cap, char* dmy, size_t dmy_cap) {
  double whole = std::floor(utc_s);
  int ms = static_cast<int>(std::lround((utc_s - whole) * 1000.0));
  if (ms >= 1000) { ms -= 1000; whole += 1.0; }
  std::time_t tt = static_cast<std::time_t>(whole);
  std::tm tm_utc;
  gmtime_r(&tt, &tm_utc);
  std::snprintf(hms, hms_cap, "%02d%02d%02d.%03d", tm_utc.tm_hour, tm_utc.tm_min, tm_utc.tm_sec, ms);
  std::snprintf(dmy, dmy_cap, "%02d%02d%02d", tm_utc.tm_mday, tm_utc.tm_mon + 1, tm_utc.tm_year % 100);
}

// ddmm.mmmm,N / dddmm.mmmm,E as the Venus writes them (4 decimals of minutes).
void latLon(double lat, double lon, char* out, size_t cap) {
  auto split = [](double v, int& deg, double& min) {
    double a = std::fabs(v);
    deg = static_cast<int>(a);
    min = (a - deg) * 60.0;
    if (min >= 59.99995) { min = 0.0; ++deg; }
  };
  int lat_d, lon_d;
  double lat_m, lon_m;
  split(lat, lat_d, lat_m);
  split(lon, lon_d, lon_m);
  std::snprintf(out, cap, "%02d%07.4f,%c,%03d%07.4f,%c", lat_d, lat_m, lat >= 0 ? 'N' : 'S', lon_d,
                lon_m, lon >= 0 ? 'E' : 'W');
}

}  // namespace

uint8_t nmeaChecksum(const char* s, size_t len) {
  uint8_t cs = 0;
  for (size_t i = 0; i < len; ++i) cs ^= static_cast<uint8_t>(s[i]);
  return cs;
}

size_t writeGga(const GpsFix& f, char* out, size_t cap) {
  char hms[40], dmy[40], ll[48];
  utcParts(f.utc_s, hms, sizeof hms, dmy, sizeof dmy);
  int n;
  if (f.valid) {
    latLon(f.lat_deg, f.lon_deg, ll, sizeof ll);
    n = std::snprintf(out, cap, "$GPGGA,%s,%s,1,%02d,%.1f,%.1f,M,%.1f,M,,0000", hms, ll,
                      f.satellites_used, f.hdop, f.alt_msl_m, f.geoid_separation_m);
  } else {
    n = std::snprintf(out, cap, "$GPGGA,%s,,,,,0,00,,,M,,M,,0000", hms);
  }
  return (n > 0 && static_cast<size_t>(n) < cap) ? finish(out, cap, n) : 0;
}

size_t writeGsa(const GpsFix& f, char* out, size_t cap) {
  int n = std::snprintf(out, cap, "$GPGSA,A,%d", f.valid ? 3 : 1);
  int listed = 0;
  for (int i = 0; i < f.sats_in_view && listed < 12 && n > 0 && static_cast<size_t>(n) < cap; ++i) {
    if (!f.valid || !f.sats[i].used) continue;
    n += std::snprintf(out + n, cap - n, ",%02d", f.sats[i].prn);
    ++listed;
  }
  for (; listed < 12 && n > 0 && static_cast<size_t>(n) < cap; ++listed) n += std::snprintf(out + n, cap - n, ",");
  if (n <= 0 || static_cast<size_t>(n) >= cap) return 0;
  if (f.valid)
    n += std::snprintf(out + n, cap - n, ",%.1f,%.1f,%.1f", f.pdop, f.hdop, f.vdop);
  else
    n += std::snprintf(out + n, cap - n, ",,,");
  return (n > 0 && static_cast<size_t>(n) < cap) ? finish(out, cap, n) : 0;
}

int gsvCount(const GpsFix& f) { return f.sats_in_view <= 0 ? 1 : (f.sats_in_view + 3) / 4; }

size_t writeGsv(const GpsFix& f, int index, char* out, size_t cap) {
  int total = gsvCount(f);
  int n = std::snprintf(out, cap, "$GPGSV,%d,%d,%02d", total, index + 1, f.sats_in_view);
  for (int i = index * 4; i < f.sats_in_view && i < index * 4 + 4 && n > 0 && static_cast<size_t>(n) < cap; ++i) {
    const SatelliteInView& s = f.sats[i];
    if (s.snr_dbhz > 0)
      n += std::snprintf(out + n, cap - n, ",%02d,%02d,%03d,%02d", s.prn, s.elevation_deg, s.azimuth_deg, s.snr_dbhz);
    else
      n += std::snprintf(out + n, cap - n, ",%02d,%02d,%03d,", s.prn, s.elevation_deg, s.azimuth_deg);
  }
  return (n > 0 && static_cast<size_t>(n) < cap) ? finish(out, cap, n) : 0;
}

size_t writeRmc(const GpsFix& f, char* out, size_t cap) {
  char hms[40], dmy[40], ll[48];
  utcParts(f.utc_s, hms, sizeof hms, dmy, sizeof dmy);
  int n;
  if (f.valid) {
    latLon(f.lat_deg, f.lon_deg, ll, sizeof ll);
    n = std::snprintf(out, cap, "$GPRMC,%s,A,%s,%.1f,%.1f,%s,,,A", hms, ll, f.speed_mps * kKnotsPerMps,
                      f.course_deg, dmy);
  } else {
    n = std::snprintf(out, cap, "$GPRMC,%s,V,,,,,,,%s,,,N", hms, dmy);
  }
  return (n > 0 && static_cast<size_t>(n) < cap) ? finish(out, cap, n) : 0;
}

size_t writeVtg(const GpsFix& f, char* out, size_t cap) {
  int n;
  if (f.valid)
    n = std::snprintf(out, cap, "$GPVTG,%.1f,T,,M,%.1f,N,%.1f,K,A", f.course_deg,
                      f.speed_mps * kKnotsPerMps, f.speed_mps * 3.6);
  else
    n = std::snprintf(out, cap, "$GPVTG,,T,,M,,N,,K,N");
  return (n > 0 && static_cast<size_t>(n) < cap) ? finish(out, cap, n) : 0;
}

}  // namespace sim
}  // namespace imu_board
