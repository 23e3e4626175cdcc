// Epoch assembly: which sentences make one fix, and what the fix says.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gps_nmea_bridge/nmea_stream.h"

using namespace gps_nmea;

namespace {

std::string with_checksum(const std::string& body) {
  unsigned sum = 0;
  for (std::size_t i = 1; i < body.size(); ++i) sum ^= static_cast<unsigned char>(body[i]);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", sum);
  return body + buf;
}

// Feeds sentences one by one with stamps 0, 1, 2, ... and records, for every fix, how
// many sentences had been fed when it came out.
struct SentenceFeed {
  std::vector<Fix> fixes;
  std::vector<int> emitted_after;
  NmeaStream stream;
  int fed = 0;

  void feed(const std::vector<std::string>& bodies) {
    for (const auto& b : bodies) {
      const std::string line = with_checksum(b) + "\r\n";
      ++fed;
      stream.feed(line.data(), line.size(), static_cast<double>(fed), [&](const Fix& f) {
        fixes.push_back(f);
        emitted_after.push_back(fed);
      });
    }
  }
  void finish() {
    stream.finish([&](const Fix& f) {
      fixes.push_back(f);
      emitted_after.push_back(-1);
    });
  }
};

std::string hhmmss(int s, int tenths = 0) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d%02d%02d.%d0", s / 3600, s / 60 % 60, s % 60, tenths);
  return buf;
}

std::vector<std::string> rmc_first_cycle(int t) {
  const std::string ts = hhmmss(t);
  return {"$GPRMC," + ts + ",A,5155.55442,N,00434.65873,E,10.0,90.0,210810,,,A",
          "$GPVTG,90.0,T,,M,10.0,N,18.52,K,A",
          "$GPGGA," + ts + ",5155.55442,N,00434.65873,E,1,06,2.51,-4.0,M,46.0,M,,",
          "$GPGSA,A,3,27,15,09,28,18,08,,,,,,,3.33,2.51,2.20",
          "$GPGSV,1,1,04,05,04,187,,08,11,078,29,09,43,270,37,12,03,212,",
          "$GPGLL,5155.55442,N,00434.65873,E," + ts + ",A,A"};
}

TEST(Epochs, RmcFirstReceiverMergesOneCyclePerFix) {
  SentenceFeed run;
  for (int t = 100; t < 105; ++t) run.feed(rmc_first_cycle(t));
  run.finish();
  ASSERT_EQ(run.fixes.size(), 5u);
  for (std::size_t i = 0; i < run.fixes.size(); ++i) {
    const Fix& f = run.fixes[i];
    EXPECT_DOUBLE_EQ(*f.time_s, 100.0 + i);
    EXPECT_EQ(f.sentence_count, 6);
    EXPECT_NEAR(*f.lat_deg, 51.925907, 1e-6);
    EXPECT_DOUBLE_EQ(*f.alt_msl_m, -4.0);
    EXPECT_DOUBLE_EQ(*f.geoid_sep_m, 46.0);
    EXPECT_DOUBLE_EQ(*f.alt_ellipsoid_m(), 42.0);
    EXPECT_DOUBLE_EQ(*f.hdop, 2.51);
    EXPECT_DOUBLE_EQ(*f.vdop, 2.20);
    EXPECT_DOUBLE_EQ(*f.pdop, 3.33);
    EXPECT_EQ(*f.mode, 3);
    EXPECT_EQ(*f.quality, 1);
    EXPECT_EQ(*f.sats_used, 6);
    EXPECT_EQ(*f.sats_in_view, 4);
    EXPECT_NEAR(*f.speed_mps, 5.144444, 1e-6);
    EXPECT_DOUBLE_EQ(*f.course_deg, 90.0);
    EXPECT_EQ(f.date->year, 2010);
    EXPECT_EQ(f.systems, kGps);
    EXPECT_DOUBLE_EQ(f.stamp, 1.0 + 6 * i);  // stamp of the cycle's first sentence
  }
  // From the third cycle on, the learned last sentence (GLL) closes the epoch at once.
  EXPECT_EQ(run.emitted_after[2], 18);
  EXPECT_EQ(run.emitted_after[3], 24);
}

TEST(Epochs, GgaFirstReceiverAndLeadingTimelessSentences) {
  // VTG and GSA lead each cycle, before any timed sentence.
  SentenceFeed run;
  for (int t = 200; t < 204; ++t) {
    const std::string ts = hhmmss(t);
    run.feed({"$GPVTG,45.0,T,,M,2.0,N,3.704,K,A",
              "$GPGSA,A,2,27,15,09,,,,,,,,,,3.3,2.5,",
              "$GPGGA," + ts + ",5155.55442,N,00434.65873,E,1,03,2.5,,M,,M,,",
              "$GPRMC," + ts + ",A,5155.55442,N,00434.65873,E,2.0,45.0,210810,,,A"});
  }
  run.finish();
  ASSERT_EQ(run.fixes.size(), 4u);
  for (std::size_t i = 1; i < run.fixes.size(); ++i) {
    const Fix& f = run.fixes[i];
    EXPECT_EQ(f.sentence_count, 4) << i;
    EXPECT_DOUBLE_EQ(*f.time_s, 200.0 + i);
    EXPECT_EQ(*f.mode, 2);
    EXPECT_FALSE(f.alt_msl_m);   // empty field: absent, not 0
    EXPECT_FALSE(f.vdop);
    EXPECT_FALSE(f.alt_ellipsoid_m());
    EXPECT_DOUBLE_EQ(*f.course_deg, 45.0);
  }
}

TEST(Epochs, TenHertzReceiver) {
  SentenceFeed run;
  for (int k = 0; k < 30; ++k) {
    const std::string ts = hhmmss(300 + k / 10, k % 10);
    run.feed({"$GNRMC," + ts + ",A,4846.4008666,N,00854.7249096,E,0.011,,200420,,,R,V",
              "$GNGGA," + ts + ",4846.4008666,N,00854.7249096,E,4,12,0.47,419.166,M,47.535,M,0.0,0000"});
  }
  run.finish();
  ASSERT_EQ(run.fixes.size(), 30u);
  for (std::size_t i = 1; i < run.fixes.size(); ++i) {
    EXPECT_NEAR(*run.fixes[i].time_s - *run.fixes[i - 1].time_s, 0.1, 1e-9);
    EXPECT_EQ(run.fixes[i].sentence_count, 2);
    EXPECT_EQ(*run.fixes[i].quality, 4);
  }
}

TEST(Epochs, FrozenClockRepeatsStillSplitCycles) {
  SentenceFeed run;
  for (int k = 0; k < 4; ++k) {
    run.feed({"$GPRMC,000000.00,V,,,,,,,,,,N", "$GPGGA,000000.00,,,,,0,00,,,M,,M,,"});
  }
  run.finish();
  EXPECT_EQ(run.fixes.size(), 4u);
}

TEST(Epochs, NoFixGivesNoPosition) {
  SentenceFeed run;
  // Placeholder zeros with a "not valid" status (as in the cold-boot log).
  run.feed({"$GPRMC,235948.00,V,0000.0000,N,00000.0000,E,,,161206,,,N",
            "$GPGGA,235948.00,0000.0000,N,00000.0000,E,0,00,0.0,,M,,M,,",
            "$GPGSA,A,1,,,,,,,,,,,,,,,"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  const Fix& f = run.fixes[0];
  EXPECT_FALSE(f.has_position());
  EXPECT_EQ(*f.mode, 1);
  EXPECT_EQ(*f.quality, 0);
  EXPECT_FALSE(f.hdop);  // "0.0" is no DOP
  EXPECT_FALSE(f.speed_mps);
}

TEST(Epochs, GsaSaysNoFixOverridesAValidLookingSentence) {
  SentenceFeed run;
  run.feed({"$GPGGA,100000.00,5155.55442,N,00434.65873,E,1,06,2.51,-4.0,M,46.0,M,,",
            "$GPGSA,A,1,,,,,,,,,,,,,,,"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  EXPECT_FALSE(run.fixes[0].has_position());
}

TEST(Epochs, LateSentenceForAnEarlyClosedEpochIsDropped) {
  SentenceFeed run;
  for (int t = 10; t < 13; ++t) run.feed(rmc_first_cycle(t));  // learns GLL as the end
  run.feed({"$GPZDA," + hhmmss(12) + ",21,08,2010,00,00"});    // after GLL, same time
  run.feed(rmc_first_cycle(13));
  run.finish();
  ASSERT_EQ(run.fixes.size(), 4u);
  EXPECT_EQ(run.stream.assembler().counters().late, 1u);
  EXPECT_DOUBLE_EQ(*run.fixes[3].time_s, 13.0);
}

TEST(Epochs, GstSigmasMultiGnssAndGnsMode) {
  SentenceFeed run;
  const std::string ts = hhmmss(500);
  run.feed({"$GNGNS," + ts + ",4846.4008666,N,00854.7249096,E,RRN,16,0.6,419.2,47.5,1.0,0000,S",
            "$GNGSA,A,3,01,11,31,,,,,,,,,,1.2,0.6,1.0,1",
            "$GNGSA,A,3,67,83,,,,,,,,,,,1.2,0.6,1.0,2",
            "$GPGST," + ts + ",0.006,0.023,0.020,273.6,0.023,0.020,0.031"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  const Fix& f = run.fixes[0];
  EXPECT_EQ(*f.quality, 4);
  EXPECT_EQ(f.systems, kGps | kGlonass);
  EXPECT_DOUBLE_EQ(*f.sigma_lat_m, 0.023);
  EXPECT_DOUBLE_EQ(*f.sigma_alt_m, 0.031);
  EXPECT_DOUBLE_EQ(*f.alt_ellipsoid_m(), 419.2 + 47.5);
  EXPECT_EQ(*f.sats_used, 16);
  EXPECT_EQ(*f.mode, 3);
}

TEST(Epochs, VtgSpeedInKmhWhenKnotsAbsent) {
  SentenceFeed run;
  run.feed({"$GPRMC,100000.00,A,5155.55442,N,00434.65873,E,,,210810,,,A",
            "$GPVTG,180.0,T,,M,,N,36.0,K,A"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(*run.fixes[0].speed_mps, 10.0);
  EXPECT_DOUBLE_EQ(*run.fixes[0].course_deg, 180.0);
}

}  // namespace

namespace {

TEST(Epochs, GsaPerSystemInterleavedWithGsv) {
  // GPS and GLONASS GSA each followed by its GSVs, GSA first in the cycle.
  SentenceFeed run;
  for (int t = 600; t < 604; ++t) {
    const std::string ts = hhmmss(t);
    run.feed({"$GPGSA,A,3,01,11,31,,,,,,,,,,1.2,0.6,1.0",
              "$GPGSV,1,1,03,01,53,280,36,11,29,301,24,31,55,223,37",
              "$GLGSA,A,3,67,83,,,,,,,,,,,1.2,0.6,1.0",
              "$GLGSV,1,1,02,67,37,078,27,83,62,349,26",
              "$GNGGA," + ts + ",4846.4008666,N,00854.7249096,E,1,05,0.6,419.2,M,47.5,M,,",
              "$GNRMC," + ts + ",A,4846.4008666,N,00854.7249096,E,1.0,45.0,200420,,,A"});
  }
  run.finish();
  ASSERT_EQ(run.fixes.size(), 4u);
  for (std::size_t i = 0; i < run.fixes.size(); ++i) {
    const Fix& f = run.fixes[i];
    EXPECT_EQ(f.sentence_count, 6) << i;
    EXPECT_DOUBLE_EQ(*f.time_s, 600.0 + i);
    EXPECT_EQ(*f.sats_in_view, 5);
    EXPECT_EQ(f.systems, kGps | kGlonass);
  }
}

}  // namespace

namespace {

TEST(Epochs, CycleEndingWithAGsvGroupClosesAfterItsLastPart) {
  SentenceFeed run;
  for (int t = 700; t < 705; ++t) {
    const std::string ts = hhmmss(t);
    run.feed({"$GPRMC," + ts + ",A,5155.55442,N,00434.65873,E,1.0,90.0,210810,,,A",
              "$GPGGA," + ts + ",5155.55442,N,00434.65873,E,1,06,2.51,-4.0,M,46.0,M,,",
              "$GPGSV,3,1,09,05,04,187,,08,11,078,29,09,43,270,37,12,03,212,",
              "$GPGSV,3,2,09,15,78,214,34,17,25,106,18,18,32,294,39,22,13,324,20",
              "$GPGSV,3,3,09,24,04,342,"});
  }
  run.finish();
  ASSERT_EQ(run.fixes.size(), 5u);
  for (std::size_t i = 0; i < run.fixes.size(); ++i) {
    EXPECT_EQ(run.fixes[i].sentence_count, 5) << i;
    EXPECT_EQ(*run.fixes[i].sats_in_view, 9);
  }
  EXPECT_EQ(run.emitted_after[3], 20);  // at the third GSV of the fourth cycle
}

}  // namespace

namespace {

TEST(Epochs, RmcOnlyUbloxWithNavStatusVKeepsPositionAndSpeed) {
  SentenceFeed run;
  run.feed({"$GNRMC,092542.00,A,4846.4008666,N,00854.7249096,E,1.944,90.0,200420,,,A,V"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  const Fix& f = run.fixes[0];
  ASSERT_TRUE(f.has_position());
  EXPECT_NEAR(*f.speed_mps, 1.0, 1e-3);
  EXPECT_EQ(*f.mode, 2);
}

}  // namespace

namespace {

TEST(Epochs, QualityFromRmcModeWithoutGga) {
  SentenceFeed run;
  run.feed({"$GPRMC,100000.00,A,5155.55442,N,00434.65873,E,1.0,90.0,210810,,,D"});
  run.feed({"$GPRMC,100001.00,A,5155.55442,N,00434.65873,E,1.0,90.0,210810,,,E"});
  run.feed({"$GPRMC,100002.00,A,5155.55442,N,00434.65873,E,1.0,90.0,210810,,"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 3u);
  EXPECT_EQ(run.fixes[0].quality.value_or(-1), 2);
  EXPECT_EQ(run.fixes[1].quality.value_or(-1), 6);  // dead reckoning
  EXPECT_FALSE(run.fixes[2].quality);                // NMEA 2.0: not said
}

}  // namespace

namespace {

TEST(Epochs, RepairedRmcGivesVelocityAndDate) {
  // Motorola T805: no magnetic-variation direction, the mode in its place.
  SentenceFeed run;
  run.feed({"$GPRMC,212614.879,A,4839.9488,N,00214.8863,E,0.56,344.41,181207,0,A"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 1u);
  ASSERT_TRUE(run.fixes[0].speed_mps);
  EXPECT_NEAR(*run.fixes[0].speed_mps, 0.56 * 1852.0 / 3600.0, 1e-9);
  EXPECT_DOUBLE_EQ(*run.fixes[0].course_deg, 344.41);
  ASSERT_TRUE(run.fixes[0].date);
  EXPECT_EQ(run.fixes[0].date->year, 2007);
  EXPECT_EQ(run.stream.parser().counters().repaired, 1u);
}

}  // namespace

namespace {

TEST(Epochs, HeadingFromHdtAndValidThsOnlyInvalidThsCounted) {
  SentenceFeed run;
  run.feed({"$GPRMC,100000.00,A,5155.55442,N,00434.65873,E,10.0,45.0,210810,,,A", "$GPHDT,30.5,T"});
  run.feed({"$GPRMC,100001.00,A,5155.55442,N,00434.65873,E,10.0,45.0,210810,,,A", "$GNTHS,90.0,A"});
  run.feed({"$GPRMC,100002.00,A,5155.55442,N,00434.65873,E,10.0,45.0,210810,,,A", "$GNTHS,200.0,V"});
  run.feed({"$GPRMC,100003.00,A,5155.55442,N,00434.65873,E,10.0,45.0,210810,,,A", "$GNTHS,350.0,E"});
  run.feed({"$GPRMC,100004.00,A,5155.55442,N,00434.65873,E,10.0,45.0,210810,,,A", "$GNTHS,10.0,X"});
  run.finish();
  ASSERT_EQ(run.fixes.size(), 5u);
  ASSERT_TRUE(run.fixes[0].heading_deg);
  EXPECT_DOUBLE_EQ(*run.fixes[0].heading_deg, 30.5);
  ASSERT_TRUE(run.fixes[1].heading_deg);
  EXPECT_DOUBLE_EQ(*run.fixes[1].heading_deg, 90.0);
  EXPECT_FALSE(run.fixes[2].heading_deg);  // V: invalid
  ASSERT_TRUE(run.fixes[3].heading_deg);   // E: estimated, still a heading
  EXPECT_DOUBLE_EQ(*run.fixes[3].heading_deg, 350.0);
  EXPECT_FALSE(run.fixes[4].heading_deg);  // not a mode NMEA defines
  EXPECT_EQ(run.stream.assembler().counters().heading_invalid, 2u);
  // The heading never replaces the course over ground.
  EXPECT_DOUBLE_EQ(*run.fixes[0].course_deg, 45.0);
}

}  // namespace
