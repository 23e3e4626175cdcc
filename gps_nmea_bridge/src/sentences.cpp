#include "gps_nmea_bridge/sentences.h"

namespace gps_nmea {
namespace {

// Range checks that turn a parsed but impossible value into "malformed".
bool non_negative(const std::optional<double>& v) { return !v || *v >= 0.0; }
bool in_range(const std::optional<int>& v, int lo, int hi) { return !v || (*v >= lo && *v <= hi); }
bool in_range(const std::optional<double>& v, double lo, double hi) {
  return !v || (*v >= lo && *v <= hi);
}
// A unit letter field: empty or exactly `unit`.
bool unit_is(std::string_view s, char unit) { return s.empty() || (s.size() == 1 && s[0] == unit); }

}  // namespace

const char* to_string(SentenceType type) {
  static const char* const kNames[] = {"GGA", "RMC", "GSA", "GSV", "VTG", "GLL",
                                       "ZDA", "GST", "GNS", "HDT", "THS"};
  const auto i = static_cast<std::size_t>(type);
  return i < sizeof(kNames) / sizeof(kNames[0]) ? kNames[i] : "?";
}

uint8_t systems_of_talker(char a, char b) {
  if (a == 'G') {
    switch (b) {
      case 'P': return kGps;
      case 'L': return kGlonass;
      case 'A': return kGalileo;
      case 'B': return kBeidou;
      case 'Q': return kQzss;
      case 'I': return kNavic;
      default: return 0;
    }
  }
  if (a == 'B' && b == 'D') return kBeidou;
  if (a == 'Q' && b == 'Z') return kQzss;
  return 0;
}

uint8_t systems_of_system_id(int id) {
  switch (id) {
    case 1: return kGps;
    case 2: return kGlonass;
    case 3: return kGalileo;
    case 4: return kBeidou;
    case 5: return kQzss;
    case 6: return kNavic;
    default: return 0;
  }
}

uint8_t systems_of_prn(int prn) {
  if (prn >= 1 && prn <= 64) return kGps;  // 33-64: SBAS, augmenting GPS
  if (prn >= 65 && prn <= 96) return kGlonass;
  if (prn >= 193 && prn <= 200) return kQzss;
  if ((prn >= 201 && prn <= 237) || (prn >= 401 && prn <= 437)) return kBeidou;
  if (prn >= 301 && prn <= 336) return kGalileo;
  return 0;
}

std::optional<double> Sentence::time_s() const {
  switch (type) {
    case SentenceType::kGGA: return gga.time_s;
    case SentenceType::kRMC: return rmc.time_s;
    case SentenceType::kGLL: return gll.time_s;
    case SentenceType::kZDA: return zda.time_s;
    case SentenceType::kGST: return gst.time_s;
    case SentenceType::kGNS: return gns.time_s;
    default: return std::nullopt;
  }
}

bool decode_gga(const Fields& f, Gga* o) {
  *o = Gga{};
  return parse_time_of_day(f[1], &o->time_s) && parse_angle(f[2], f[3], true, &o->lat_deg) &&
         parse_angle(f[4], f[5], false, &o->lon_deg) && parse_int(f[6], &o->quality) &&
         parse_int(f[7], &o->sats_used) && parse_double(f[8], &o->hdop) &&
         parse_double(f[9], &o->alt_msl_m) && unit_is(f[10], 'M') &&
         parse_double(f[11], &o->geoid_sep_m) && unit_is(f[12], 'M') &&
         parse_double(f[13], &o->dgps_age_s) && in_range(o->quality, 0, 9) &&
         in_range(o->sats_used, 0, 255) && non_negative(o->hdop) && non_negative(o->dgps_age_s);
}

// A mode indicator letter (NMEA 2.3+): autonomous, differential, estimated, float RTK,
// manual, not valid, precise, RTK, simulator.
bool is_mode_letter(std::string_view s) {
  return s.size() == 1 && std::string_view("ADEFMNPRS").find(s[0]) != std::string_view::npos;
}

bool decode_rmc(const Fields& f, Rmc* o) {
  *o = Rmc{};
  // Receivers that leave out a field put the mode indicator one or two places early:
  //   ...,ddmmyy,magvar,mode*hh  (Motorola T805: no magnetic-variation direction)
  //   ...,ddmmyy,mode*hh         (no magnetic variation at all)
  // A letter that cannot be a number or an E/W direction there is unambiguous. The fields
  // before it are the standard ones, so such a sentence is decoded and marked repaired.
  std::string_view magvar_field = f[10], direction = f[11], mode = f[12], nav_status = f[13];
  if (f.count == 12 && direction != "E" && direction != "W" && is_mode_letter(direction)) {
    direction = {};
    mode = f[11];
    o->repaired = true;
  } else if (f.count == 11 && is_mode_letter(f[10])) {
    magvar_field = {};
    direction = {};
    mode = f[10];
    o->repaired = true;
  }
  std::optional<double> magvar;
  if (!(parse_time_of_day(f[1], &o->time_s) && parse_char(f[2], &o->status) &&
        parse_angle(f[3], f[4], true, &o->lat_deg) &&
        parse_angle(f[5], f[6], false, &o->lon_deg) && parse_double(f[7], &o->speed_knots) &&
        parse_double(f[8], &o->course_deg) && parse_ddmmyy(f[9], &o->date) &&
        parse_double(magvar_field, &magvar) && parse_char(mode, &o->mode) &&
        parse_char(nav_status, &o->nav_status) && non_negative(o->speed_knots) &&
        in_range(o->course_deg, 0.0, 360.0))) {
    return false;
  }
  if (magvar) {
    if (direction == "W") o->magvar_deg = -*magvar;
    else if (direction == "E") o->magvar_deg = magvar;
    else if (!direction.empty()) return false;
    // Without a direction only a zero variation has a known sign.
    else if (!o->repaired || *magvar == 0.0) o->magvar_deg = magvar;
  }
  return true;
}

bool decode_gsa(const Fields& f, Gsa* o) {
  *o = Gsa{};
  if (!parse_char(f[1], &o->selection) || !parse_int(f[2], &o->fix_type) ||
      !in_range(o->fix_type, 1, 3)) {
    return false;
  }
  // Standard layout: 12 satellite slots (fields 3-14), PDOP, HDOP, VDOP, and since
  // NMEA 4.11 a system id. Receivers with more slots keep the DOPs (and id) at the end.
  std::size_t dop_at = 15;
  bool has_system_id = f.count > 18;
  if (f.count > 19) dop_at = f.count - 4;
  for (std::size_t i = 3; i < dop_at && i < f.count; ++i) {
    std::optional<int> prn;
    if (!parse_int(f[i], &prn) || !in_range(prn, 1, 999)) return false;
    if (prn && o->prn_count < static_cast<int>(o->prn.size())) o->prn[o->prn_count++] = *prn;
  }
  return parse_double(f[dop_at], &o->pdop) && parse_double(f[dop_at + 1], &o->hdop) &&
         parse_double(f[dop_at + 2], &o->vdop) &&
         (!has_system_id || parse_int(f[dop_at + 3], &o->system_id)) &&
         non_negative(o->pdop) && non_negative(o->hdop) && non_negative(o->vdop);
}

bool decode_gsv(const Fields& f, Gsv* o) {
  *o = Gsv{};
  if (!parse_int(f[1], &o->message_count) || !parse_int(f[2], &o->message_number) ||
      !parse_int(f[3], &o->sats_in_view) || !in_range(o->sats_in_view, 0, 255)) {
    return false;
  }
  std::size_t end = f.count;
  if (end > 4 && (end - 4) % 4 == 1) {  // NMEA 4.11 signal id after the satellites
    if (!parse_int(f[end - 1], &o->signal_id)) return false;
    --end;
  }
  for (std::size_t i = 4; i < end; i += 4) {
    GsvSatellite s;
    std::optional<int> prn;
    if (!parse_int(f[i], &prn) || !parse_int(f[i + 1], &s.elevation_deg) ||
        !parse_int(f[i + 2], &s.azimuth_deg) || !parse_int(f[i + 3], &s.snr_dbhz) ||
        !in_range(s.elevation_deg, -90, 90) || !in_range(s.azimuth_deg, 0, 360) ||
        !in_range(s.snr_dbhz, 0, 99)) {
      return false;
    }
    if (!prn) continue;  // empty slot
    s.prn = *prn;
    if (o->satellite_count < static_cast<int>(o->satellite.size())) {
      o->satellite[o->satellite_count++] = s;
    }
  }
  return true;
}

bool decode_vtg(const Fields& f, Vtg* o) {
  *o = Vtg{};
  if (f.count == 5 && f[2] != "T") {
    // NMEA 1.x/2.0 layout without unit letters: true course, magnetic course, knots, km/h.
    return parse_double(f[1], &o->course_true_deg) &&
           parse_double(f[2], &o->course_magnetic_deg) && parse_double(f[3], &o->speed_knots) &&
           parse_double(f[4], &o->speed_kmh) && in_range(o->course_true_deg, 0.0, 360.0) &&
           non_negative(o->speed_knots) && non_negative(o->speed_kmh);
  }
  return parse_double(f[1], &o->course_true_deg) && unit_is(f[2], 'T') &&
         parse_double(f[3], &o->course_magnetic_deg) && unit_is(f[4], 'M') &&
         parse_double(f[5], &o->speed_knots) && unit_is(f[6], 'N') &&
         parse_double(f[7], &o->speed_kmh) && unit_is(f[8], 'K') && parse_char(f[9], &o->mode) &&
         in_range(o->course_true_deg, 0.0, 360.0) && non_negative(o->speed_knots) &&
         non_negative(o->speed_kmh);
}

bool decode_gll(const Fields& f, Gll* o) {
  *o = Gll{};
  return parse_angle(f[1], f[2], true, &o->lat_deg) &&
         parse_angle(f[3], f[4], false, &o->lon_deg) && parse_time_of_day(f[5], &o->time_s) &&
         parse_char(f[6], &o->status) && parse_char(f[7], &o->mode);
}

bool decode_zda(const Fields& f, Zda* o) {
  *o = Zda{};
  return parse_time_of_day(f[1], &o->time_s) && parse_int(f[2], &o->day) &&
         parse_int(f[3], &o->month) && parse_int(f[4], &o->year) &&
         parse_int(f[5], &o->zone_hours) && parse_int(f[6], &o->zone_minutes) &&
         in_range(o->day, 1, 31) && in_range(o->month, 1, 12) && in_range(o->year, 1980, 9999);
}

bool decode_gst(const Fields& f, Gst* o) {
  *o = Gst{};
  return parse_time_of_day(f[1], &o->time_s) && parse_double(f[2], &o->rms_m) &&
         parse_double(f[3], &o->semi_major_m) && parse_double(f[4], &o->semi_minor_m) &&
         parse_double(f[5], &o->orientation_deg) && parse_double(f[6], &o->sigma_lat_m) &&
         parse_double(f[7], &o->sigma_lon_m) && parse_double(f[8], &o->sigma_alt_m) &&
         non_negative(o->rms_m) && non_negative(o->semi_major_m) &&
         non_negative(o->semi_minor_m) && non_negative(o->sigma_lat_m) &&
         non_negative(o->sigma_lon_m) && non_negative(o->sigma_alt_m);
}

bool decode_gns(const Fields& f, Gns* o) {
  *o = Gns{};
  const std::string_view mode = f[6];
  if (mode.size() > o->mode.size()) return false;
  for (char c : mode) {
    if (c < 'A' || c > 'Z') return false;
    o->mode[o->mode_count++] = c;
  }
  return parse_time_of_day(f[1], &o->time_s) && parse_angle(f[2], f[3], true, &o->lat_deg) &&
         parse_angle(f[4], f[5], false, &o->lon_deg) && parse_int(f[7], &o->sats_used) &&
         parse_double(f[8], &o->hdop) && parse_double(f[9], &o->alt_msl_m) &&
         parse_double(f[10], &o->geoid_sep_m) && parse_double(f[11], &o->dgps_age_s) &&
         parse_char(f[13], &o->nav_status) && in_range(o->sats_used, 0, 255) &&
         non_negative(o->hdop);
}

bool decode_hdt(const Fields& f, Heading* o) {
  *o = Heading{};
  return parse_double(f[1], &o->heading_deg) && unit_is(f[2], 'T') &&
         in_range(o->heading_deg, 0.0, 360.0);
}

bool decode_ths(const Fields& f, Heading* o) {
  *o = Heading{};
  return parse_double(f[1], &o->heading_deg) && parse_char(f[2], &o->mode) &&
         in_range(o->heading_deg, 0.0, 360.0);
}

}  // namespace gps_nmea
