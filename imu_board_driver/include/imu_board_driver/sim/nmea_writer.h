// NMEA 0183 sentences as the SkyTraq Venus6 receivers write them (GGA, GSA, GSV, RMC,
// VTG, talker GP), with their checksums, from a fix. Host-only.
#pragma once

#include <cstddef>
#include <cstdint>

namespace imu_board {
namespace sim {

struct SatelliteInView {
  int prn;
  int elevation_deg;
  int azimuth_deg;
  int snr_dbhz;  // 0: not tracked
  bool used;
};

struct GpsFix {
  double utc_s = 0.0;          // seconds since the Unix epoch (UTC)
  bool valid = false;          // false: no fix (outage)
  double lat_deg = 0.0, lon_deg = 0.0;
  double alt_msl_m = 0.0;
  double geoid_separation_m = 0.0;
  double speed_mps = 0.0;      // over ground
  double course_deg = 0.0;     // true, clockwise from north
  double hdop = 99.9, vdop = 99.9, pdop = 99.9;
  int satellites_used = 0;
  const SatelliteInView* sats = nullptr;
  int sats_in_view = 0;
};

// XOR of the characters between '$' and '*' (exclusive) of a sentence.
uint8_t nmeaChecksum(const char* sentence_without_dollar, size_t len);

// Each writes one sentence "$GP...*hh" (no CR LF) into out and returns its length
// (0 if it did not fit).
size_t writeGga(const GpsFix& fix, char* out, size_t cap);
size_t writeGsa(const GpsFix& fix, char* out, size_t cap);
// GSV is split into sentences of 4 satellites; index from 0 to gsvCount(fix) - 1.
int gsvCount(const GpsFix& fix);
size_t writeGsv(const GpsFix& fix, int index, char* out, size_t cap);
size_t writeRmc(const GpsFix& fix, char* out, size_t cap);
size_t writeVtg(const GpsFix& fix, char* out, size_t cap);

}  // namespace sim
}  // namespace imu_board
