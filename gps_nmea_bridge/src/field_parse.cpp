#include "gps_nmea_bridge/field_parse.h"

namespace gps_nmea {
namespace {

bool two_digits(const char* p, int* out) {
  if (p[0] < '0' || p[0] > '9' || p[1] < '0' || p[1] > '9') return false;
  *out = (p[0] - '0') * 10 + (p[1] - '0');
  return true;
}

}  // namespace

bool parse_angle(std::string_view value, std::string_view hemisphere, bool is_latitude,
                 std::optional<double>* out_deg) {
  out_deg->reset();
  if (value.empty() && hemisphere.empty()) return true;
  if (value.empty() || hemisphere.size() != 1) return false;
  const char h = hemisphere[0];
  double sign = 1.0;
  if (is_latitude) {
    if (h == 'S') sign = -1.0;
    else if (h != 'N') return false;
  } else {
    if (h == 'W') sign = -1.0;
    else if (h != 'E') return false;
  }
  // The degrees are the digits before the last two of the integer part; parsing the two
  // parts separately keeps every digit the receiver sent.
  const std::size_t dot = value.find('.');
  const std::size_t int_len = dot == std::string_view::npos ? value.size() : dot;
  if (int_len < 3 || value[0] == '-') return false;
  std::optional<int> degrees;
  std::optional<double> minutes;
  if (!parse_int(value.substr(0, int_len - 2), &degrees) ||
      !parse_double(value.substr(int_len - 2), &minutes) || !degrees || !minutes) {
    return false;
  }
  if (*degrees < 0 || *minutes < 0.0 || *minutes >= 60.0) return false;
  const double deg = *degrees + *minutes / 60.0;
  if (deg > (is_latitude ? 90.0 : 180.0)) return false;
  *out_deg = sign * deg;
  return true;
}

bool parse_time_of_day(std::string_view s, std::optional<double>* out_s) {
  out_s->reset();
  if (s.empty()) return true;
  if (s.size() < 6) return false;
  int hh = 0, mm = 0, ss = 0;
  if (!two_digits(s.data(), &hh) || !two_digits(s.data() + 2, &mm) ||
      !two_digits(s.data() + 4, &ss)) {
    return false;
  }
  if (hh > 23 || mm > 59 || ss > 60) return false;  // 60: leap second
  double fraction = 0.0;
  if (s.size() > 6) {
    if (s[6] != '.') return false;
    double scale = 0.1;
    for (std::size_t i = 7; i < s.size(); ++i) {
      if (s[i] < '0' || s[i] > '9') return false;
      fraction += (s[i] - '0') * scale;
      scale *= 0.1;
    }
  }
  *out_s = hh * 3600.0 + mm * 60.0 + ss + fraction;
  return true;
}

bool parse_ddmmyy(std::string_view s, std::optional<Date>* out) {
  out->reset();
  if (s.empty()) return true;
  if (s.size() != 6) return false;
  Date d;
  int yy = 0;
  if (!two_digits(s.data(), &d.day) || !two_digits(s.data() + 2, &d.month) ||
      !two_digits(s.data() + 4, &yy)) {
    return false;
  }
  if (d.day < 1 || d.day > 31 || d.month < 1 || d.month > 12) return false;
  d.year = yy < 80 ? 2000 + yy : 1900 + yy;
  *out = d;
  return true;
}

}  // namespace gps_nmea
