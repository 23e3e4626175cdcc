#include "gps_nmea_bridge/epoch_assembler.h"

#include <cstring>

namespace gps_nmea {
namespace {

constexpr double kKnotsToMps = 1852.0 / 3600.0;

// A DOP of 0 is physically impossible (no-fix receivers send "0.0"): not a value.
std::optional<double> dop_value(const std::optional<double>& dop) {
  if (dop && *dop > 0.0) return dop;
  return std::nullopt;
}

template <class T>
void fill(std::optional<T>* target, const std::optional<T>& value) {
  if (!target->has_value() && value.has_value()) *target = value;
}

// Slot of a talker in the per-talker satellites-in-view table.
int talker_slot(const char talker[2]) {
  switch (systems_of_talker(talker[0], talker[1])) {
    case kGps: return 0;
    case kGlonass: return 1;
    case kGalileo: return 2;
    case kBeidou: return 3;
    case kQzss: return 4;
    case kNavic: return 5;
    default: return talker[0] == 'G' && talker[1] == 'N' ? 6 : 7;
  }
}

// GNS mode letter to the GGA quality it corresponds to.
int quality_of_gns_mode(char m) {
  switch (m) {
    case 'A': return 1;
    case 'D': return 2;
    case 'P': return 3;
    case 'R': return 4;
    case 'F': return 5;
    case 'E': return 6;
    case 'M': return 7;
    case 'S': return 8;
    default: return 0;
  }
}

// RMC/GLL/VTG mode indicator (NMEA 2.3+): 'N' (not valid) voids the data; empty (older
// receivers) does not.
bool mode_valid(char mode) { return mode != 'N'; }

}  // namespace

bool EpochAssembler::seen(uint32_t kind) const {
  for (int i = 0; i < kind_count_; ++i) {
    if (kinds_[i] == kind) return true;
  }
  return false;
}

bool EpochAssembler::closed_seen(uint32_t kind) const {
  for (int i = 0; i < closed_kind_count_; ++i) {
    if (closed_kinds_[i] == kind) return true;
  }
  return false;
}

bool EpochAssembler::starts_new_epoch(const Sentence& s, uint32_t kind,
                                      const std::optional<int64_t>& time_key) const {
  if (time_key && time_key_ms_ && *time_key != *time_key_ms_) return true;
  if (s.type == SentenceType::kGSV) return false;
  if (s.type == SentenceType::kGSA) {
    const bool previous_was_gsa = (last_kind_ & 0xff) == static_cast<uint32_t>(SentenceType::kGSA) + 1;
    return seen(kind) && !previous_was_gsa;
  }
  return seen(kind);
}

void EpochAssembler::merge(const Sentence& s) {
  ++fix_.sentence_count;
  if (s.type != SentenceType::kGSV) has_fix_content_ = true;
  const uint8_t talker_systems = systems_of_talker(s.talker[0], s.talker[1]);
  switch (s.type) {
    case SentenceType::kGGA: {
      const Gga& g = s.gga;
      fill(&fix_.time_s, g.time_s);
      fill(&fix_.quality, g.quality);
      fill(&fix_.sats_used, g.sats_used);
      if (g.quality && *g.quality > 0) {
        // GGA carries the most digits and the altitude: it wins over RMC/GLL.
        if (g.lat_deg && g.lon_deg) {
          fix_.lat_deg = g.lat_deg;
          fix_.lon_deg = g.lon_deg;
        }
        fill(&fix_.alt_msl_m, g.alt_msl_m);
        fill(&fix_.geoid_sep_m, g.geoid_sep_m);
        fill(&fix_.hdop, dop_value(g.hdop));
        fix_.systems |= talker_systems;
      } else if (g.quality) {
        invalid_said_ = true;
      }
      break;
    }
    case SentenceType::kGNS: {
      const Gns& g = s.gns;
      fill(&fix_.time_s, g.time_s);
      int quality = 0;
      for (int i = 0; i < g.mode_count; ++i) {
        const int q = quality_of_gns_mode(g.mode[i]);
        if (q > quality) quality = q;
        // NMEA 4.x: one letter per system in the order GPS, GLONASS, Galileo, BeiDou,
        // QZSS, NavIC.
        if (q > 0 && i < 6) fix_.systems |= static_cast<uint8_t>(1u << i);
      }
      if (g.mode_count > 0) fill(&fix_.quality, std::optional<int>(quality));
      // The NMEA 4.1 navigational status is an integrity flag; 'V' there means "no
      // integrity information" (u-blox sends it with every RTK fix), not "invalid".
      const bool valid = quality > 0;
      if (valid) {
        if (g.lat_deg && g.lon_deg && !fix_.has_position()) {
          fix_.lat_deg = g.lat_deg;
          fix_.lon_deg = g.lon_deg;
        }
        fill(&fix_.alt_msl_m, g.alt_msl_m);
        fill(&fix_.geoid_sep_m, g.geoid_sep_m);
        fill(&fix_.sats_used, g.sats_used);
        fill(&fix_.hdop, dop_value(g.hdop));
        fix_.systems |= talker_systems;
      } else if (g.mode_count > 0) {
        invalid_said_ = true;
      }
      break;
    }
    case SentenceType::kRMC: {
      const Rmc& r = s.rmc;
      fill(&fix_.time_s, r.time_s);
      fill(&fix_.date, r.date);
      if (rmc_mode_ == '\0') rmc_mode_ = r.mode;
      // nav_status (NMEA 4.1) is not a validity flag: see GNS above.
      if (r.status == 'A' && mode_valid(r.mode)) {
        if (r.lat_deg && r.lon_deg && !fix_.has_position()) {
          fix_.lat_deg = r.lat_deg;
          fix_.lon_deg = r.lon_deg;
        }
        if (r.speed_knots && !fix_.speed_mps) fix_.speed_mps = *r.speed_knots * kKnotsToMps;
        fill(&fix_.course_deg, r.course_deg);
        fix_.systems |= talker_systems;
      } else {
        invalid_said_ = true;
      }
      break;
    }
    case SentenceType::kGLL: {
      const Gll& g = s.gll;
      fill(&fix_.time_s, g.time_s);
      // NMEA 1.5 GLL has no status field: its position then counts as valid.
      if ((g.status == 'A' || g.status == '\0') && mode_valid(g.mode)) {
        if (g.lat_deg && g.lon_deg && !fix_.has_position()) {
          fix_.lat_deg = g.lat_deg;
          fix_.lon_deg = g.lon_deg;
        }
        fix_.systems |= talker_systems;
      } else {
        invalid_said_ = true;
      }
      break;
    }
    case SentenceType::kVTG: {
      const Vtg& v = s.vtg;
      if (mode_valid(v.mode)) {
        if (!fix_.speed_mps) {
          if (v.speed_knots) fix_.speed_mps = *v.speed_knots * kKnotsToMps;
          else if (v.speed_kmh) fix_.speed_mps = *v.speed_kmh / 3.6;
        }
        fill(&fix_.course_deg, v.course_true_deg);
      }
      break;
    }
    case SentenceType::kGSA: {
      const Gsa& g = s.gsa;
      if (g.fix_type && (!gsa_fix_type_ || *g.fix_type > *gsa_fix_type_)) gsa_fix_type_ = g.fix_type;
      if (!g.fix_type || *g.fix_type >= 2) {  // a no-fix GSA's DOPs mean nothing
        fill(&fix_.pdop, dop_value(g.pdop));
        fill(&fix_.hdop, dop_value(g.hdop));
        fill(&fix_.vdop, dop_value(g.vdop));
      }
      if (g.fix_type && *g.fix_type >= 2) {
        gsa_prn_count_ += g.prn_count;
        uint8_t systems = g.system_id ? systems_of_system_id(*g.system_id) : 0;
        if (systems == 0) systems = talker_systems;
        if (systems == 0) {
          for (int i = 0; i < g.prn_count; ++i) systems |= systems_of_prn(g.prn[i]);
        }
        if (g.prn_count > 0) gsa_systems_ |= systems;
      }
      break;
    }
    case SentenceType::kGSV: {
      const Gsv& g = s.gsv;
      int& slot = in_view_by_talker_[talker_slot(s.talker)];
      if (g.sats_in_view && *g.sats_in_view > slot) slot = *g.sats_in_view;
      break;
    }
    case SentenceType::kZDA: {
      const Zda& z = s.zda;
      fill(&fix_.time_s, z.time_s);
      if (!fix_.date && z.day && z.month && z.year) fix_.date = Date{*z.year, *z.month, *z.day};
      break;
    }
    case SentenceType::kGST: {
      const Gst& g = s.gst;
      fill(&fix_.sigma_lat_m, g.sigma_lat_m);
      fill(&fix_.sigma_lon_m, g.sigma_lon_m);
      fill(&fix_.sigma_alt_m, g.sigma_alt_m);
      fill(&fix_.range_rms_m, g.rms_m);
      break;
    }
    case SentenceType::kHDT:
      fill(&fix_.heading_deg, s.heading.heading_deg);
      break;
    case SentenceType::kTHS:
      // NMEA 4.1 mode: A autonomous, E estimated (dead reckoning), M manual, S simulator,
      // V invalid; anything else is no valid heading either.
      if (std::strchr("AEMS", s.heading.mode) != nullptr && s.heading.mode != '\0') {
        fill(&fix_.heading_deg, s.heading.heading_deg);
      } else {
        ++counters_.heading_invalid;
      }
      break;
    case SentenceType::kCount:
      break;
  }
}

Fix EpochAssembler::finished_fix() const {
  Fix fix = fix_;
  if (gsa_fix_type_) {
    fix.mode = gsa_fix_type_;
  } else if (fix.has_position()) {
    fix.mode = fix.alt_msl_m ? 3 : 2;
  } else if (invalid_said_) {
    fix.mode = 1;
  }
  if (fix.mode && *fix.mode < 2) {
    // The receiver says it has no fix: no position may leave this epoch, whatever an
    // individual sentence claimed.
    fix.lat_deg.reset();
    fix.lon_deg.reset();
    fix.alt_msl_m.reset();
    fix.speed_mps.reset();
    fix.course_deg.reset();
  }
  if (!fix.sats_used && gsa_prn_count_ > 0) fix.sats_used = gsa_prn_count_;
  // Without GGA/GNS the RMC mode letter tells the kind of fix (E: dead reckoning is no
  // satellite fix, D: differential, R/F: RTK).
  if (!fix.quality && rmc_mode_ != '\0') fix.quality = quality_of_gns_mode(rmc_mode_);
  fix.systems |= gsa_systems_;
  int in_view = 0;
  bool any_view = false;
  for (int n : in_view_by_talker_) {
    if (n >= 0) {
      in_view += n;
      any_view = true;
    }
  }
  // A GN talker's GSV counts all systems already; never add it to the per-system ones.
  if (in_view_by_talker_[6] >= 0) in_view = in_view_by_talker_[6];
  if (any_view) fix.sats_in_view = in_view;
  return fix;
}

void EpochAssembler::note_epoch_end() {
  if (last_kind_ != 0 && last_kind_ == previous_end_) learned_end_ = last_kind_;
  previous_end_ = last_kind_;
  closed_time_key_ms_ = time_key_ms_;
  closed_kinds_ = kinds_;
  closed_kind_count_ = kind_count_;
  closed_early_ = false;

  open_ = false;
  time_key_ms_.reset();
  kind_count_ = 0;
  last_kind_ = 0;
  invalid_said_ = false;
  rmc_mode_ = '\0';
  gsa_fix_type_.reset();
  gsa_prn_count_ = 0;
  gsa_systems_ = 0;
  has_fix_content_ = false;
}

}  // namespace gps_nmea
