// The parser's rules, one test each: checksums, empty fields, talkers, NMEA versions,
// line ends, noise.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gps_nmea_bridge/log_reader.h"
#include "gps_nmea_bridge/nmea_stream.h"

using namespace gps_nmea;

namespace {

// Appends "*hh" with the right checksum.
std::string with_checksum(const std::string& body, bool lower_case = false) {
  unsigned sum = 0;
  for (std::size_t i = 1; i < body.size(); ++i) sum ^= static_cast<unsigned char>(body[i]);
  char buf[8];
  std::snprintf(buf, sizeof buf, lower_case ? "*%02x" : "*%02X", sum);
  return body + buf;
}

ParseOutcome parse(const std::string& frame, Sentence* s, ParserOptions options = {}) {
  SentenceParser parser(options);
  return parser.parse(frame, s);
}

std::vector<std::string> split_all(const std::string& bytes, SplitterCounters* counters = nullptr) {
  LineSplitter splitter;
  std::vector<std::string> frames;
  splitter.feed(bytes.data(), bytes.size(), [&](std::string_view f) { frames.emplace_back(f); });
  if (counters) *counters = splitter.counters();
  return frames;
}

const std::string kGga = "$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,";

TEST(Checksum, GoodUpperAndLowerCaseAccepted) {
  Sentence s;
  EXPECT_EQ(parse(with_checksum(kGga), &s), ParseOutcome::kDecoded);
  EXPECT_EQ(parse(with_checksum(kGga, true), &s), ParseOutcome::kDecoded);
  // Real lower-case capture (Magellan eC-10).
  EXPECT_EQ(parse("$GPRMC,205150.00,V,,,,,,,,,,,V*4a", &s), ParseOutcome::kDecoded);
}

TEST(Checksum, WrongOrDamagedRejected) {
  Sentence s;
  std::string bad = with_checksum(kGga);
  bad[bad.size() - 1] = bad[bad.size() - 1] == '0' ? '1' : '0';
  EXPECT_EQ(parse(bad, &s), ParseOutcome::kBadChecksum);
  EXPECT_EQ(parse(kGga + "*", &s), ParseOutcome::kBadChecksum);
  EXPECT_EQ(parse(kGga + "*6", &s), ParseOutcome::kBadChecksum);
  EXPECT_EQ(parse(kGga + "*ZZ", &s), ParseOutcome::kBadChecksum);
  // One flipped data digit.
  std::string flipped = with_checksum(kGga);
  flipped[20] = flipped[20] == '1' ? '2' : '1';
  EXPECT_EQ(parse(flipped, &s), ParseOutcome::kBadChecksum);
}

TEST(Checksum, MissingAcceptedOrRejectedByOption) {
  Sentence s;
  SentenceParser lenient;
  EXPECT_EQ(lenient.parse(kGga, &s), ParseOutcome::kDecoded);
  EXPECT_EQ(lenient.counters().no_checksum, 1u);
  SentenceParser strict(ParserOptions{true});
  EXPECT_EQ(strict.parse(kGga, &s), ParseOutcome::kChecksumMissing);
  EXPECT_EQ(strict.counters().no_checksum, 1u);
  EXPECT_EQ(strict.counters().decoded, 0u);
}

TEST(Fields, EmptyFieldsAreAbsentNeverZero) {
  Sentence s;
  ASSERT_EQ(parse(with_checksum("$GPGGA,,,,,,0,,,,,,,,"), &s), ParseOutcome::kDecoded);
  EXPECT_FALSE(s.gga.time_s);
  EXPECT_FALSE(s.gga.lat_deg);
  EXPECT_FALSE(s.gga.lon_deg);
  EXPECT_FALSE(s.gga.sats_used);
  EXPECT_FALSE(s.gga.hdop);
  EXPECT_FALSE(s.gga.alt_msl_m);
  EXPECT_FALSE(s.gga.geoid_sep_m);
  EXPECT_EQ(s.gga.quality.value_or(-1), 0);
  ASSERT_EQ(parse(with_checksum("$GPRMC,,V,,,,,,,,,,N"), &s), ParseOutcome::kDecoded);
  EXPECT_FALSE(s.rmc.speed_knots);
  EXPECT_FALSE(s.rmc.course_deg);
  EXPECT_FALSE(s.rmc.date);
  ASSERT_EQ(parse(with_checksum("$GPVTG,,T,,M,0.117,N,0.216,K,A"), &s), ParseOutcome::kDecoded);
  EXPECT_FALSE(s.vtg.course_true_deg);
  EXPECT_DOUBLE_EQ(*s.vtg.speed_knots, 0.117);
}

TEST(Fields, ShortSentencesOfOlderVersionsParse) {
  Sentence s;
  // NMEA 2.0 RMC without the mode field, GSA without system id, GLL without time.
  ASSERT_EQ(parse(with_checksum("$GPRMC,085033.00,A,5355.17512,N,02730.04479,E,0.835,284.07,050210,,"), &s),
            ParseOutcome::kDecoded);
  EXPECT_EQ(s.rmc.mode, '\0');
  ASSERT_EQ(parse(with_checksum("$GPGLL,5355.17512,N,02730.04479,E"), &s), ParseOutcome::kDecoded);
  EXPECT_FALSE(s.gll.time_s);
  EXPECT_NEAR(*s.gll.lat_deg, 53.919585333, 1e-9);
}

TEST(Fields, GarbageInAFieldMakesTheSentenceMalformed) {
  Sentence s;
  SentenceParser parser;
  EXPECT_EQ(parser.parse(with_checksum("$GPGGA,085032.00,53x5.17581,N,02730.04649,E,1,04,1.0,267.5,M,25.0,M,,"), &s),
            ParseOutcome::kMalformed);
  EXPECT_EQ(parser.parse(with_checksum("$GPGGA,085032.00,5375.17581,N,02730.04649,E,1,04,1.0,267.5,M,25.0,M,,"), &s),
            ParseOutcome::kMalformed);  // 75 minutes
  EXPECT_EQ(parser.parse(with_checksum("$GPGGA,085032.00,5355.17581,X,02730.04649,E,1,04,1.0,267.5,M,25.0,M,,"), &s),
            ParseOutcome::kMalformed);  // hemisphere
  EXPECT_EQ(parser.parse(with_checksum("$GPGGA,256032.00,5355.17581,N,02730.04649,E,1,04,1.0,267.5,M,25.0,M,,"), &s),
            ParseOutcome::kMalformed);  // hour 25
  EXPECT_EQ(parser.parse(with_checksum("$GPRMC,085033.00,A,5355.17512,N,02730.04479,E,nan,284.07,050210,,,A"), &s),
            ParseOutcome::kMalformed);
  EXPECT_EQ(parser.counters().malformed, 5u);
}

TEST(Talkers, AnyTalkerDecodes) {
  for (const char* talker : {"GP", "GL", "GA", "GB", "BD", "GQ", "GN", "GI", "QZ", "XY"}) {
    Sentence s;
    std::string body = kGga;
    body[1] = talker[0];
    body[2] = talker[1];
    ASSERT_EQ(parse(with_checksum(body), &s), ParseOutcome::kDecoded) << talker;
    EXPECT_EQ(s.type, SentenceType::kGGA);
    EXPECT_EQ(s.talker[0], talker[0]);
    EXPECT_EQ(s.talker[1], talker[1]);
  }
  EXPECT_EQ(systems_of_talker('G', 'P'), kGps);
  EXPECT_EQ(systems_of_talker('G', 'L'), kGlonass);
  EXPECT_EQ(systems_of_talker('G', 'A'), kGalileo);
  EXPECT_EQ(systems_of_talker('G', 'B'), kBeidou);
  EXPECT_EQ(systems_of_talker('B', 'D'), kBeidou);
  EXPECT_EQ(systems_of_talker('G', 'N'), 0);
}

TEST(Talkers, ProprietaryAndUnknownAreSkippedAndCounted) {
  SentenceParser parser;
  Sentence s;
  EXPECT_EQ(parser.parse(with_checksum("$PSTI,030,232712.000,A"), &s), ParseOutcome::kProprietary);
  EXPECT_EQ(parser.parse(with_checksum("$PUBX,00,081350.00"), &s), ParseOutcome::kProprietary);
  EXPECT_EQ(parser.parse(with_checksum("$GPTXT,01,01,02,u-blox ag"), &s), ParseOutcome::kUnknown);
  EXPECT_EQ(parser.parse(with_checksum("$GPRMB,V,,,,,,,,,,,,V"), &s), ParseOutcome::kUnknown);
  EXPECT_EQ(parser.parse("$SkyTraq,Venus6", &s), ParseOutcome::kUnknown);
  EXPECT_EQ(parser.counters().proprietary, 2u);
  EXPECT_EQ(parser.counters().unknown, 3u);
}

TEST(Sentences, VtgCourseIsDegreesAndSpeedsInBothUnits) {
  Sentence s;
  ASSERT_EQ(parse(with_checksum("$GPVTG,287.04,T,,M,0.774,N,1.435,K,A"), &s), ParseOutcome::kDecoded);
  EXPECT_DOUBLE_EQ(*s.vtg.course_true_deg, 287.04);
  EXPECT_DOUBLE_EQ(*s.vtg.speed_kmh, 1.435);
  // NMEA 1.x layout without unit letters.
  ASSERT_EQ(parse(with_checksum("$GPVTG,054.7,034.4,005.5,010.2"), &s), ParseOutcome::kDecoded);
  EXPECT_DOUBLE_EQ(*s.vtg.course_true_deg, 54.7);
  EXPECT_DOUBLE_EQ(*s.vtg.course_magnetic_deg, 34.4);
  EXPECT_DOUBLE_EQ(*s.vtg.speed_knots, 5.5);
}

TEST(Sentences, GsaWithAndWithoutSystemId) {
  Sentence s;
  ASSERT_EQ(parse(with_checksum("$GNGSA,A,3,01,11,31,14,22,32,04,25,03,,,,1.56,0.91,1.27"), &s),
            ParseOutcome::kDecoded);
  EXPECT_EQ(s.gsa.prn_count, 9);
  EXPECT_FALSE(s.gsa.system_id);
  EXPECT_DOUBLE_EQ(*s.gsa.vdop, 1.27);
  ASSERT_EQ(parse(with_checksum("$GNGSA,A,3,67,83,76,,,,,,,,,,1.56,0.91,1.27,2"), &s),
            ParseOutcome::kDecoded);
  EXPECT_EQ(s.gsa.system_id.value_or(-1), 2);
  EXPECT_EQ(systems_of_system_id(*s.gsa.system_id), kGlonass);
  EXPECT_DOUBLE_EQ(*s.gsa.pdop, 1.56);
}

TEST(Sentences, RmcNavStatusGnsModeGstZdaHdtThs) {
  Sentence s;
  ASSERT_EQ(parse("$GNRMC,092542.00,A,4846.4008666,N,00854.7249096,E,0.011,,200420,,,R,V*01", &s),
            ParseOutcome::kDecoded);
  EXPECT_EQ(s.rmc.mode, 'R');
  EXPECT_EQ(s.rmc.nav_status, 'V');
  EXPECT_EQ(s.rmc.date->year, 2020);
  ASSERT_EQ(parse(with_checksum("$GNGNS,112257.00,3844.24011,N,00908.43828,W,AN,03,10.5,,,,,V"), &s),
            ParseOutcome::kDecoded);
  EXPECT_EQ(s.gns.mode_count, 2);
  EXPECT_EQ(s.gns.mode[0], 'A');
  EXPECT_EQ(s.gns.mode[1], 'N');
  EXPECT_EQ(s.gns.nav_status, 'V');
  ASSERT_EQ(parse(with_checksum("$GPGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031"), &s),
            ParseOutcome::kDecoded);
  EXPECT_DOUBLE_EQ(*s.gst.sigma_alt_m, 0.031);
  ASSERT_EQ(parse("$GPZDA,232712.000,28,03,2016,00,00*5D", &s), ParseOutcome::kDecoded);
  EXPECT_EQ(*s.zda.year, 2016);
  ASSERT_EQ(parse(with_checksum("$HEHDT,271.3,T"), &s), ParseOutcome::kDecoded);
  EXPECT_DOUBLE_EQ(*s.heading.heading_deg, 271.3);
  ASSERT_EQ(parse(with_checksum("$GNTHS,77.52,A"), &s), ParseOutcome::kDecoded);
  EXPECT_EQ(s.type, SentenceType::kTHS);
  EXPECT_EQ(s.heading.mode, 'A');
}

TEST(Sentences, LatLonKeepAllDigits) {
  Sentence s;
  ASSERT_EQ(parse("$GNGGA,092542.00,4846.4008666,N,00854.7249096,E,4,12,0.47,419.166,M,47.535,M,0.0,0000*66", &s),
            ParseOutcome::kDecoded);
  EXPECT_NEAR(*s.gga.lat_deg, 48.0 + 46.4008666 / 60.0, 1e-12);
  EXPECT_NEAR(*s.gga.lon_deg, 8.0 + 54.7249096 / 60.0, 1e-12);
  ASSERT_EQ(parse(with_checksum("$GPGGA,1,3404.1237962,S,12118.8472460,W,1,05,5.1,1.0,M,,M,,"), &s),
            ParseOutcome::kMalformed);  // time "1"
  ASSERT_EQ(parse(with_checksum("$GPGGA,232712,3404.1237962,S,12118.8472460,W,1,05,5.1,1.0,M,,M,,"), &s),
            ParseOutcome::kDecoded);
  EXPECT_LT(*s.gga.lat_deg, 0.0);
  EXPECT_LT(*s.gga.lon_deg, 0.0);
  EXPECT_DOUBLE_EQ(*s.gga.time_s, 23 * 3600 + 27 * 60 + 12);
}

TEST(Splitter, LineEndsCrLfCrOnlyLfOnly) {
  const std::string a = with_checksum(kGga);
  for (const std::string end : {"\r\n", "\r", "\n", "\n\r"}) {
    const auto frames = split_all(a + end + a + end);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0], a);
    EXPECT_EQ(frames[1], a);
  }
}

TEST(Splitter, DoubledDollarAndCutOffSentences) {
  const std::string a = with_checksum(kGga);
  SplitterCounters c;
  auto frames = split_all("$" + a + "\r\n", &c);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], a);
  EXPECT_EQ(c.truncated, 1u);
  // A sentence cut off by the next one.
  frames = split_all("$GPGSV,3,1,11,23,87" + a + "\r\n", &c);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], a);
}

TEST(Splitter, OverLongLinesAreDroppedAndTheNextSentenceSurvives) {
  const std::string a = with_checksum(kGga);
  SplitterCounters c;
  const auto frames = split_all("$GPGGA," + std::string(5000, '1') + "\r\n" + a + "\r\n", &c);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], a);
  EXPECT_EQ(c.overlong, 1u);
}

TEST(Splitter, BinaryNoiseSurvives) {
  const std::string a = with_checksum(kGga);
  std::string noise;
  uint32_t x = 12345;  // fixed-seed LCG: deterministic
  for (int i = 0; i < 100000; ++i) {
    x = x * 1103515245u + 12345u;
    noise.push_back(static_cast<char>(x >> 24));
  }
  NmeaStream stream;
  int fixes = 0;
  const std::string input = noise + "\r\n" + a + "\r\n" + noise + "\n" + a + "\n" +
                            std::string("\0\0\0\xff", 4) + a + "\r\n";
  stream.feed(input.data(), input.size(), 0.0, [&](const Fix&) { ++fixes; });
  stream.finish([&](const Fix&) { ++fixes; });
  // The three good GGAs (same time) end up decoded; all noise is rejected or counted.
  EXPECT_GE(stream.parser().counters().decoded, 3u);
  EXPECT_EQ(fixes, 3);  // three GGAs of the same time: the repeat rule splits them
  EXPECT_GT(stream.splitter().counters().noise_bytes, 0u);
}

TEST(Splitter, ChunkBoundariesDoNotMatter) {
  const std::string a = with_checksum(kGga) + "\r\n";
  const std::string input = a + a + a;
  for (std::size_t chunk = 1; chunk <= input.size(); ++chunk) {
    LineSplitter splitter;
    int frames = 0;
    for (std::size_t i = 0; i < input.size(); i += chunk) {
      splitter.feed(input.data() + i, std::min(chunk, input.size() - i),
                    [&](std::string_view f) { frames += f == a.substr(0, a.size() - 2); });
    }
    EXPECT_EQ(frames, 3) << "chunk " << chunk;
  }
}

TEST(Splitter, CommentLinesAreSkipped) {
  CommentFilter filter;
  std::string out;
  const std::string in = "# $GPGGA in a comment\r\n" + with_checksum(kGga) + "\n#x\n";
  filter.feed(in.data(), in.size(), [&](const char* p, std::size_t n) { out.append(p, n); });
  EXPECT_EQ(out.find('#'), std::string::npos);
  EXPECT_EQ(split_all(out), std::vector<std::string>{with_checksum(kGga)});
}

}  // namespace

namespace {

// RMC as some receivers send it, with a field left out before the mode indicator.
TEST(LenientRmc, ModeInTheDirectionPlaceIsRepaired) {
  // Motorola T805 (gpsd's regression logs): magnetic variation "0", no E/W, then the mode.
  SentenceParser parser;
  Sentence s;
  ASSERT_EQ(parser.parse("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,0,A*77", &s),
            ParseOutcome::kDecoded);
  EXPECT_TRUE(s.rmc.repaired);
  EXPECT_EQ(s.rmc.mode, 'A');
  EXPECT_DOUBLE_EQ(*s.rmc.speed_knots, 0.56);
  EXPECT_DOUBLE_EQ(*s.rmc.course_deg, 344.41);
  ASSERT_TRUE(s.rmc.date);
  EXPECT_EQ(s.rmc.date->year, 2007);
  EXPECT_EQ(s.rmc.date->month, 12);
  EXPECT_EQ(s.rmc.date->day, 18);
  ASSERT_TRUE(s.rmc.magvar_deg);
  EXPECT_EQ(*s.rmc.magvar_deg, 0.0);
  EXPECT_EQ(parser.counters().repaired, 1u);
  EXPECT_EQ(parser.counters().malformed, 0u);
}

TEST(LenientRmc, ModeInTheVariationPlaceIsRepaired) {
  SentenceParser parser;
  Sentence s;
  ASSERT_EQ(parser.parse(with_checksum("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,D"), &s),
            ParseOutcome::kDecoded);
  EXPECT_TRUE(s.rmc.repaired);
  EXPECT_EQ(s.rmc.mode, 'D');
  EXPECT_FALSE(s.rmc.magvar_deg);
  EXPECT_EQ(parser.counters().repaired, 1u);
}

TEST(LenientRmc, StandardLayoutsAreNotRepaired) {
  SentenceParser parser;
  Sentence s;
  // NMEA 2.0 without a mode, variation east (Magellan eC-10, gpsd's logs).
  ASSERT_EQ(parser.parse("$GPRMC,205206.00,A,4405.556,N,12118.398,W,000.0,000.0,090605,0.0,E*49", &s),
            ParseOutcome::kDecoded);
  EXPECT_FALSE(s.rmc.repaired);
  EXPECT_EQ(s.rmc.mode, '\0');
  // Variation west: its sign is kept.
  ASSERT_EQ(parser.parse(with_checksum("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,3.5,W,A"), &s),
            ParseOutcome::kDecoded);
  EXPECT_FALSE(s.rmc.repaired);
  EXPECT_DOUBLE_EQ(*s.rmc.magvar_deg, -3.5);
  EXPECT_EQ(parser.counters().repaired, 0u);
}

TEST(LenientRmc, AVariationWithoutDirectionHasNoSign) {
  Sentence s;
  ASSERT_EQ(parse(with_checksum("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,2.5,A"), &s),
            ParseOutcome::kDecoded);
  EXPECT_TRUE(s.rmc.repaired);
  EXPECT_FALSE(s.rmc.magvar_deg);  // east or west is unknown: dropped, the rest kept
  EXPECT_DOUBLE_EQ(*s.rmc.speed_knots, 0.56);
}

TEST(LenientRmc, WhatIsReallyMalformedStaysRefused) {
  SentenceParser parser;
  Sentence s;
  const std::string head = "$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,";
  for (const char* tail : {"0,X",       // not a direction, not a mode
                           "0,AA",      // two letters
                           "x,A",       // variation not a number
                           "0,Q,A",     // a 13-field sentence with a bad direction
                           "Z",         // not a mode letter in the variation place
                           "0,A,A,A,A"}) {
    EXPECT_EQ(parser.parse(with_checksum(head + tail), &s), ParseOutcome::kMalformed) << tail;
  }
  EXPECT_EQ(parser.parse(with_checksum("$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,361.0,181207,0,A"), &s),
            ParseOutcome::kMalformed);  // course out of range, repaired or not
  EXPECT_EQ(parser.counters().repaired, 0u);
  EXPECT_EQ(parser.counters().malformed, 7u);
}

}  // namespace
