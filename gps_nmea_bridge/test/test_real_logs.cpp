// The parser on real receivers' logs: gpsd's regression captures against gpsd's own
// decoding (the .chk files), the cold-boot log's damage counts, and the
// nmea_navsat_driver test log.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "data_dir.h"
#include "gps_nmea_bridge/log_reader.h"
#include "gps_nmea_bridge/nmea_stream.h"

using gps_nmea::Fix;

namespace {

struct Decoded {
  std::vector<Fix> fixes;
  gps_nmea::ParserCounters parser;
  gps_nmea::SplitterCounters splitter;
};

Decoded decode_log(const std::string& path) {
  Decoded d;
  std::string content, error;
  EXPECT_TRUE(gps_nmea::read_file(path, &content, &error)) << error;
  gps_nmea::NmeaStream stream;
  gps_nmea::CommentFilter comments;
  auto keep = [&](const Fix& f) { d.fixes.push_back(f); };
  comments.feed(content.data(), content.size(),
                [&](const char* p, std::size_t n) { stream.feed(p, n, 0.0, keep); });
  stream.finish(keep);
  d.parser = stream.parser().counters();
  d.splitter = stream.splitter().counters();
  return d;
}

// A tiny extractor for gpsd's flat JSON lines: the number (or string) after "key":.
std::optional<double> json_number(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const auto at = line.find(needle);
  if (at == std::string::npos) return std::nullopt;
  const char* begin = line.data() + at + needle.size();
  double v = 0.0;
  const auto r = std::from_chars(begin, line.data() + line.size(), v);
  if (r.ec != std::errc()) return std::nullopt;
  return v;
}

std::optional<std::string> json_string(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\":\"";
  const auto at = line.find(needle);
  if (at == std::string::npos) return std::nullopt;
  const auto begin = at + needle.size();
  const auto end = line.find('"', begin);
  if (end == std::string::npos) return std::nullopt;
  return line.substr(begin, end - begin);
}

// gpsd's TPV time "2010-02-05T08:50:33.000Z" -> time of day in ms. The date is not
// compared: gpsd moves two-digit years by its own GPS-week-rollover guesses.
std::optional<int64_t> tpv_time_key_ms(const std::string& iso) {
  if (iso.size() < 19 || iso[10] != 'T') return std::nullopt;
  std::optional<double> t;
  std::string hhmmss = iso.substr(11, 2) + iso.substr(14, 2) + iso.substr(17);
  if (!hhmmss.empty() && hhmmss.back() == 'Z') hhmmss.pop_back();
  if (!gps_nmea::parse_time_of_day(hhmmss, &t) || !t) return std::nullopt;
  return gps_nmea::time_key_ms(*t);
}

// gpsd's report for each receiver cycle: the last TPV whose time is the time of the
// cycle it was printed in (gpsd prints partial TPVs mid-cycle and, when a receiver
// sends a bad date, repeats a stale time; those are not gpsd's view of that cycle).
std::map<int64_t, std::string> gpsd_reports(const std::string& chk_path) {
  std::map<int64_t, std::string> reports;
  std::string content, error;
  EXPECT_TRUE(gps_nmea::read_file(chk_path, &content, &error)) << error;
  gps_nmea::SentenceParser parser;
  gps_nmea::Sentence sentence;
  std::optional<int64_t> cycle_ms;
  std::size_t pos = 0;
  while (pos < content.size()) {
    std::size_t end = content.find('\n', pos);
    if (end == std::string::npos) end = content.size();
    std::string line = content.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '$') {
      if (parser.parse(line, &sentence) == gps_nmea::ParseOutcome::kDecoded) {
        if (const auto t = sentence.time_s()) cycle_ms = gps_nmea::time_key_ms(*t);
      }
    } else if (line.find("\"class\":\"TPV\"") != std::string::npos) {
      const auto time = json_string(line, "time");
      if (!time) continue;
      const auto key = tpv_time_key_ms(*time);
      if (key && cycle_ms && *key == *cycle_ms) reports[*key] = line;
    }
  }
  return reports;
}

void expect_near_opt(const char* what, const std::optional<double>& mine,
                     const std::optional<double>& gpsd, double tolerance,
                     const std::string& context) {
  ASSERT_EQ(mine.has_value(), gpsd.has_value()) << what << " present in only one, " << context;
  if (mine) {
    EXPECT_NEAR(*mine, *gpsd, tolerance) << what << ", " << context;
  }
}

// Speed and track: where the receiver said them in this cycle, gpsd must agree. Where
// it did not, gpsd may still print a value it kept or derived (seen at a splice of the
// u-blox log); this parser never invents one. Returns whether a comparison was made.
bool expect_near_if_said(const char* what, const std::optional<double>& mine,
                         const std::optional<double>& gpsd, double tolerance,
                         const std::string& context) {
  if (!mine) return false;
  EXPECT_TRUE(gpsd.has_value()) << what << " said by the receiver but not by gpsd, " << context;
  if (gpsd) {
    EXPECT_NEAR(*mine, *gpsd, tolerance) << what << ", " << context;
  }
  return true;
}

class GpsdLog : public ::testing::TestWithParam<const char*> {};

TEST_P(GpsdLog, EpochsAgreeWithGpsd) {
  const std::string dir = data_dir() + "/nmea/gpsd/";
  const std::string log = dir + GetParam();
  if (!file_exists(log)) GTEST_SKIP() << "no data: " << log << " (set IMU_STACK_DATA_DIR)";
  const Decoded d = decode_log(log);
  const auto reports = gpsd_reports(log + ".chk");
  ASSERT_GE(reports.size(), 5u) << "too few gpsd reports to compare in " << log;

  std::map<int64_t, const Fix*> by_time;
  for (const Fix& f : d.fixes) {
    if (f.time_s) by_time.emplace(gps_nmea::time_key_ms(*f.time_s), &f);
  }
  const Fix* last_fix = d.fixes.empty() ? nullptr : &d.fixes.back();
  int compared = 0, speeds = 0, gpsd_speeds = 0;
  for (const auto& [key, tpv] : reports) {
    const auto it = by_time.find(key);
    ASSERT_NE(it, by_time.end()) << "no epoch for gpsd's report " << tpv;
    const Fix& fix = *it->second;
    // The log may end mid-cycle; gpsd then carries the previous cycle's values over.
    if (&fix == last_fix) continue;
    const std::string context = std::string(GetParam()) + " gpsd: " + tpv;
    expect_near_opt("lat", fix.lat_deg, json_number(tpv, "lat"), 1e-6, context);
    expect_near_opt("lon", fix.lon_deg, json_number(tpv, "lon"), 1e-6, context);
    expect_near_opt("altMSL", fix.alt_msl_m, json_number(tpv, "altMSL"), 0.01, context);
    // gpsd prints speed to 1 mm/s and track to 1e-4 degree.
    speeds += expect_near_if_said("speed", fix.speed_mps, json_number(tpv, "speed"), 1e-3, context);
    expect_near_if_said("track", fix.course_deg, json_number(tpv, "track"), 1e-4, context);
    gpsd_speeds += json_number(tpv, "speed").has_value();
    const auto mode = json_number(tpv, "mode");
    ASSERT_TRUE(mode.has_value()) << context;
    ASSERT_TRUE(fix.mode.has_value()) << context;
    EXPECT_EQ(*fix.mode, static_cast<int>(*mode)) << context;
    ++compared;
  }
  EXPECT_GE(compared, 4) << GetParam();
  // Nearly all of gpsd's speeds come from the receiver's own words in that cycle.
  EXPECT_GE(speeds + 1, gpsd_speeds) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(AllGpsdLogs, GpsdLog,
                         ::testing::Values("gp-320fw-2019-04-07-coldboot.log",
                                           "magellan-ec10.log", "neo-m8n.log",
                                           "skytraq-fix.log", "ublox-lea-5h.log",
                                           "venus634lp.log"));

TEST(RealLogs, ColdBootDamageIsCounted) {
  const std::string log = data_dir() + "/nmea/gpsd/gp-320fw-2019-04-07-coldboot.log";
  if (!file_exists(log)) GTEST_SKIP() << "no data: " << log << " (set IMU_STACK_DATA_DIR)";
  const Decoded d = decode_log(log);
  EXPECT_EQ(d.parser.bad_checksum, 29u);
  EXPECT_EQ(d.parser.no_checksum, 4u);
  // The log's first cycles have a 3D fix near Munich; after the restart none.
  ASSERT_GE(d.fixes.size(), 10u);
  int with_position = 0;
  for (const Fix& f : d.fixes) {
    if (!f.has_position()) continue;
    ++with_position;
    EXPECT_NEAR(*f.lat_deg, 48.14999, 1e-4);
    EXPECT_NEAR(*f.lon_deg, 11.58466, 1e-4);
  }
  EXPECT_EQ(with_position, 2);
}

TEST(RealLogs, NmeaNavsatDriverLogGives120Fixes) {
  const std::string log = data_dir() + "/nmea/nmea_navsat_driver/nmea.log";
  if (!file_exists(log)) GTEST_SKIP() << "no data: " << log << " (set IMU_STACK_DATA_DIR)";
  const Decoded d = decode_log(log);
  ASSERT_EQ(d.fixes.size(), 120u);
  for (const Fix& f : d.fixes) {
    ASSERT_TRUE(f.has_position());
    EXPECT_GE(*f.lat_deg, 48.7733);
    EXPECT_LE(*f.lat_deg, 48.7734);
    EXPECT_EQ(f.quality.value_or(-1), 4);  // RTK fixed
    // RMC speed although its NMEA 4.1 navigational status is 'V' (no integrity info).
    ASSERT_TRUE(f.speed_mps.has_value());
    EXPECT_LT(*f.speed_mps, 0.05);
    ASSERT_TRUE(f.alt_ellipsoid_m().has_value());
    EXPECT_NEAR(*f.alt_ellipsoid_m(), *f.alt_msl_m + 47.535, 1e-9);
  }
  // 2 Hz: consecutive epochs 0.5 s apart.
  for (std::size_t i = 1; i < d.fixes.size(); ++i) {
    EXPECT_NEAR(*d.fixes[i].time_s - *d.fixes[i - 1].time_s, 0.5, 1e-6);
  }
}

}  // namespace
