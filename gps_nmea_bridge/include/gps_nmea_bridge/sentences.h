// The decoded content of the sentences this parser knows. Every value a receiver may
// leave empty is a std::optional: empty means "not said", never zero.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "gps_nmea_bridge/field_parse.h"
#include "gps_nmea_bridge/frame.h"

namespace gps_nmea {

enum class SentenceType : uint8_t {
  kGGA, kRMC, kGSA, kGSV, kVTG, kGLL, kZDA, kGST, kGNS, kHDT, kTHS,
  kCount
};
const char* to_string(SentenceType type);

// The satellite systems, as bits (a receiver's solution may combine several).
enum GnssSystem : uint8_t {
  kGps = 1 << 0,
  kGlonass = 1 << 1,
  kGalileo = 1 << 2,
  kBeidou = 1 << 3,
  kQzss = 1 << 4,
  kNavic = 1 << 5,
};

// Systems named by a talker id: GP, GL, GA, GB/BD, GQ/QZ, GI; GN (combined) and
// anything else name none (the systems then come from GSA ids or satellite numbers).
uint8_t systems_of_talker(char a, char b);
// NMEA 4.11 GSA/GSV system id (1 GPS, 2 GLONASS, 3 Galileo, 4 BeiDou, 5 QZSS, 6 NavIC).
uint8_t systems_of_system_id(int id);
// The system of a satellite number as NMEA numbers them (GPS 1-32, SBAS 33-64 counted
// as GPS augmentation, GLONASS 65-96, QZSS 193-200, BeiDou 201-237 and 401-437,
// Galileo 301-336); 0 when unknown.
uint8_t systems_of_prn(int prn);

struct Gga {
  std::optional<double> time_s, lat_deg, lon_deg, hdop, alt_msl_m, geoid_sep_m, dgps_age_s;
  std::optional<int> quality, sats_used;
};

struct Rmc {
  std::optional<double> time_s, lat_deg, lon_deg, speed_knots, course_deg, magvar_deg;
  std::optional<Date> date;
  char status = '\0';      // 'A' valid, 'V' warning
  char mode = '\0';        // NMEA 2.3+: A autonomous, D differential, E dead reckoning,
                           // F float RTK, R RTK, N not valid, ...
  char nav_status = '\0';  // NMEA 4.1+ integrity: S safe, C caution, U unsafe, V none given
  bool repaired = false;   // a receiver's known field shift accepted (see decode_rmc)
};

struct Gsa {
  char selection = '\0';            // 'M' manual, 'A' automatic
  std::optional<int> fix_type;      // 1 no fix, 2 2D, 3 3D
  std::array<int, 12> prn{};        // used satellites, 0 = empty slot
  int prn_count = 0;
  std::optional<double> pdop, hdop, vdop;
  std::optional<int> system_id;     // NMEA 4.11
};

struct GsvSatellite {
  int prn = 0;
  std::optional<int> elevation_deg, azimuth_deg, snr_dbhz;
};

struct Gsv {
  std::optional<int> message_count, message_number, sats_in_view;
  std::array<GsvSatellite, 4> satellite{};
  int satellite_count = 0;
  std::optional<int> signal_id;  // NMEA 4.11
};

struct Vtg {
  std::optional<double> course_true_deg, course_magnetic_deg, speed_knots, speed_kmh;
  char mode = '\0';
};

struct Gll {
  std::optional<double> lat_deg, lon_deg, time_s;
  char status = '\0';
  char mode = '\0';
};

struct Zda {
  std::optional<double> time_s;
  std::optional<int> day, month, year, zone_hours, zone_minutes;
};

struct Gst {
  std::optional<double> time_s, rms_m, semi_major_m, semi_minor_m, orientation_deg,
      sigma_lat_m, sigma_lon_m, sigma_alt_m;
};

struct Gns {
  std::optional<double> time_s, lat_deg, lon_deg, hdop, alt_msl_m, geoid_sep_m, dgps_age_s;
  std::optional<int> sats_used;
  std::array<char, 8> mode{};  // one character per system: GPS, GLONASS, Galileo, BeiDou, ...
  int mode_count = 0;
  char nav_status = '\0';      // NMEA 4.1+
};

struct Heading {  // HDT or THS
  std::optional<double> heading_deg;
  char mode = '\0';  // THS only: A autonomous, E estimated, M manual, S simulator, V invalid
};

// One decoded sentence. A plain struct (not a variant) so that parsing writes in place.
struct Sentence {
  SentenceType type = SentenceType::kCount;
  char talker[2] = {0, 0};
  Gga gga;
  Rmc rmc;
  Gsa gsa;
  Gsv gsv;
  Vtg vtg;
  Gll gll;
  Zda zda;
  Gst gst;
  Gns gns;
  Heading heading;

  // The UTC time of day of the sentence, when its type carries one.
  std::optional<double> time_s() const;
};

// Decoders of the field list (fields[0] is the address). Each returns false when a field
// holds garbage; fields missing at the end (older NMEA versions) are simply absent.
bool decode_gga(const Fields& f, Gga* out);
bool decode_rmc(const Fields& f, Rmc* out);
bool decode_gsa(const Fields& f, Gsa* out);
bool decode_gsv(const Fields& f, Gsv* out);
bool decode_vtg(const Fields& f, Vtg* out);
bool decode_gll(const Fields& f, Gll* out);
bool decode_zda(const Fields& f, Zda* out);
bool decode_gst(const Fields& f, Gst* out);
bool decode_gns(const Fields& f, Gns* out);
bool decode_hdt(const Fields& f, Heading* out);
bool decode_ths(const Fields& f, Heading* out);

}  // namespace gps_nmea
