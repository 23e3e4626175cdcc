// Merges the sentences of one receiver cycle (one "epoch") into one Fix.
//
// Where an epoch ends, decided in this order:
// 1. A sentence carrying a UTC time of day that differs from the epoch's closes it.
//    Sentences without a time (GSA, GSV, VTG, HDT, old GLL) join the open epoch.
// 2. A sentence of a kind (talker + type) the open epoch already holds closes it: the
//    receiver has started its next cycle. This catches receivers that lead a cycle with
//    a time-less sentence (VTG before RMC), repeat a frozen time while searching, or
//    send no time at all. GSV never counts (several per cycle); a GSA counts only when
//    it does not follow another GSA (NMEA 4.x sends one per system, some receivers
//    with the same talker and no system id, others interleaved with their GSVs).
// 3. Once two consecutive epochs ended with the same kind of sentence, that kind is
//    taken as the receiver's last of a cycle and closes the epoch at once, so a fix is
//    not held back until the next cycle begins (a full cycle: 1 s at 1 Hz). A timed
//    sentence that still arrives for an epoch closed this way is dropped and counted
//    (late), never turned into a second fix with the same time.
// This works whether a receiver starts with RMC or GGA, at 1 to 10 Hz.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "gps_nmea_bridge/sentences.h"

namespace gps_nmea {

struct Fix {
  double stamp = 0.0;  // caller's stamp of the first sentence of the epoch
  int sentence_count = 0;

  std::optional<double> time_s;  // UTC seconds since midnight
  std::optional<Date> date;      // UTC (RMC or ZDA)
  std::optional<double> lat_deg, lon_deg;  // only from sentences that call it valid
  std::optional<double> alt_msl_m, geoid_sep_m;
  std::optional<int> quality;  // GGA fix quality (0 none, 1 GPS, 2 DGPS, 4 RTK, 5 float...)
  std::optional<int> mode;     // 1 no fix, 2 2D, 3 3D (GSA, else inferred)
  std::optional<int> sats_used, sats_in_view;
  std::optional<double> hdop, vdop, pdop;
  std::optional<double> speed_mps, course_deg;  // over ground; course from true north
  std::optional<double> sigma_lat_m, sigma_lon_m, sigma_alt_m, range_rms_m;  // GST
  std::optional<double> heading_deg;  // HDT, or THS of mode A/E/M/S; from true north
  uint8_t systems = 0;  // GnssSystem bits of the systems used in the solution

  // Height above the WGS 84 ellipsoid: MSL altitude + geoid separation, when both known.
  std::optional<double> alt_ellipsoid_m() const {
    if (alt_msl_m && geoid_sep_m) return *alt_msl_m + *geoid_sep_m;
    return std::nullopt;
  }
  bool has_position() const { return lat_deg.has_value() && lon_deg.has_value(); }
};

struct AssemblerCounters {
  uint64_t epochs = 0;        // fixes handed out
  uint64_t late = 0;          // sentences dropped for an epoch already closed (rule 3)
  uint64_t heading_invalid = 0;  // THS whose mode is V (invalid) or unknown: heading dropped
};

class EpochAssembler {
 public:
  // Adds one decoded sentence received at the caller's time `stamp` (used only to
  // stamp the fix). Calls on_fix(const Fix&) for each epoch this closes (0, 1 or 2).
  template <class OnFix>
  void add(const Sentence& sentence, double stamp, OnFix&& on_fix);

  // Closes the open epoch, if any (end of input, or the line went quiet). Timed
  // sentences of that epoch arriving afterwards count as late (rule 3).
  template <class OnFix>
  void flush(OnFix&& on_fix) {
    if (!open_) return;
    emit(on_fix);
    closed_early_ = true;
  }

  bool open() const { return open_; }
  double open_since() const { return fix_.stamp; }
  const AssemblerCounters& counters() const { return counters_; }
  // The learned last sentence kind of a cycle (for diagnostics), 0 while unknown.
  uint32_t learned_end_kind() const { return learned_end_; }
  void reset() { *this = EpochAssembler(); }

 private:
  static constexpr int kMaxKinds = 24;
  // Talker, type and (GSA, NMEA 4.11) system id: the identity of a sentence in a cycle.
  static uint32_t kind_of(const Sentence& s) {
    uint32_t system_id = 0;
    if (s.type == SentenceType::kGSA && s.gsa.system_id) {
      system_id = static_cast<uint32_t>(*s.gsa.system_id) & 0xffu;
    }
    return (system_id << 24) |
           (static_cast<uint32_t>(static_cast<unsigned char>(s.talker[0])) << 16) |
           (static_cast<uint32_t>(static_cast<unsigned char>(s.talker[1])) << 8) |
           (static_cast<uint32_t>(s.type) + 1);
  }
  bool seen(uint32_t kind) const;
  bool closed_seen(uint32_t kind) const;
  // True when `sentence` must close the open epoch before joining a new one.
  bool starts_new_epoch(const Sentence& sentence, uint32_t kind,
                        const std::optional<int64_t>& time_key) const;
  void merge(const Sentence& sentence);
  Fix finished_fix() const;
  template <class OnFix>
  void emit(OnFix& on_fix);
  void note_epoch_end();

  // The open epoch.
  bool open_ = false;
  Fix fix_;
  std::optional<int64_t> time_key_ms_;
  std::array<uint32_t, kMaxKinds> kinds_{};
  int kind_count_ = 0;
  uint32_t last_kind_ = 0;
  bool invalid_said_ = false;    // a sentence reported "no valid position"
  char rmc_mode_ = '\0';         // RMC mode letter (NMEA 2.3+), for receivers without GGA
  std::optional<int> gsa_fix_type_;
  int gsa_prn_count_ = 0;
  uint8_t gsa_systems_ = 0;
  std::array<int, 8> in_view_by_talker_{};  // GSV count per talker slot, -1 = none
  bool has_fix_content_ = false;  // anything but GSV

  // The epoch closed last (for rule 3's late sentences).
  std::optional<int64_t> closed_time_key_ms_;
  std::array<uint32_t, kMaxKinds> closed_kinds_{};
  int closed_kind_count_ = 0;
  bool closed_early_ = false;

  // Rule 3's learning.
  uint32_t previous_end_ = 0;
  uint32_t learned_end_ = 0;

  AssemblerCounters counters_;
};

template <class OnFix>
void EpochAssembler::add(const Sentence& sentence, double stamp, OnFix&& on_fix) {
  const uint32_t kind = kind_of(sentence);
  std::optional<int64_t> time_key;
  if (const auto t = sentence.time_s()) time_key = time_key_ms(*t);

  // A timed sentence for the epoch that rule 3 closed early.
  if (closed_early_ && time_key && closed_time_key_ms_ && *time_key == *closed_time_key_ms_ &&
      !closed_seen(kind) && !(open_ && time_key_ms_)) {
    ++counters_.late;
    return;
  }
  if (open_ && starts_new_epoch(sentence, kind, time_key)) emit(on_fix);
  if (!open_) {
    open_ = true;
    fix_ = Fix{};
    fix_.stamp = stamp;
    in_view_by_talker_.fill(-1);
  }
  if (time_key && !time_key_ms_) time_key_ms_ = time_key;
  merge(sentence);
  if (kind_count_ < kMaxKinds && !seen(kind)) kinds_[kind_count_++] = kind;
  last_kind_ = kind;
  // A GSV group ends a cycle only with its last part.
  const bool group_done = sentence.type != SentenceType::kGSV ||
                          sentence.gsv.message_number == sentence.gsv.message_count;
  if (learned_end_ != 0 && kind == learned_end_ && group_done) {
    emit(on_fix);
    closed_early_ = true;
  }
}

template <class OnFix>
void EpochAssembler::emit(OnFix& on_fix) {
  const bool has_content = has_fix_content_;
  const Fix fix = finished_fix();
  note_epoch_end();
  if (has_content) {
    ++counters_.epochs;
    on_fix(fix);
  }
}

}  // namespace gps_nmea
