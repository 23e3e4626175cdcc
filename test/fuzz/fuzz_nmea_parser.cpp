// libFuzzer target: arbitrary bytes as an NMEA log through gps_nmea_parser, the way
// nmea_dump and the node read it: comment filter ('#' lines of the recorded logs) ->
// line splitter -> sentence parser -> epoch assembler -> NavSatFix conversion, in chunks
// whose size the first byte picks, with or without require_checksum (its top bit).
// Checks, besides the sanitizers:
// - the parser's counters add up with the outcomes it returned, one per frame;
// - each frame is at most LineSplitter::kMaxFrameLength bytes and starts with '$';
//   split_fields never exceeds Fields::kMax;
// - every fix is finite and in range (latitude, longitude, time of day), its NavSatFix
//   covariance finite and non-negative, its ENU velocity finite;
// - NmeaStream (the chain as the node uses it) hands out the same number of fixes;
// - each line, carried in a G frame as the board forwards it, comes out of the frame
//   decoder verbatim.
// Every object is local to one call: no state leaks from one input to the next.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "gps_nmea_bridge/epoch_assembler.h"
#include "gps_nmea_bridge/frame.h"
#include "gps_nmea_bridge/line_splitter.h"
#include "gps_nmea_bridge/log_reader.h"
#include "gps_nmea_bridge/navsat_conversion.h"
#include "gps_nmea_bridge/nmea_stream.h"
#include "gps_nmea_bridge/sentence_parser.h"
#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void checkValue(const std::optional<double>& v) {
  if (v) require(std::isfinite(*v));
}

void checkFix(const gps_nmea::Fix& f) {
  for (const auto* v : {&f.time_s, &f.lat_deg, &f.lon_deg, &f.alt_msl_m, &f.geoid_sep_m,
                        &f.hdop, &f.vdop, &f.pdop, &f.speed_mps, &f.course_deg,
                        &f.sigma_lat_m, &f.sigma_lon_m, &f.sigma_alt_m, &f.range_rms_m,
                        &f.heading_deg}) {
    checkValue(*v);
  }
  if (f.lat_deg) require(std::fabs(*f.lat_deg) <= 90.0);
  if (f.lon_deg) require(std::fabs(*f.lon_deg) <= 180.0);
  if (f.time_s) require(*f.time_s >= 0.0 && *f.time_s < 86401.0);
  if (f.date) require(f.date->month >= 1 && f.date->month <= 12 && f.date->day >= 1 &&
                      f.date->day <= 31);
  require(f.sentence_count > 0);
  // Without and with a geoid model's separation for receivers that do not send it.
  for (const std::optional<double>& geoid : {std::optional<double>(), std::optional<double>(40.0)}) {
    const gps_nmea::NavSatResult r = gps_nmea::to_navsat(f, gps_nmea::ConversionConfig{}, geoid);
    for (double c : r.covariance) require(std::isfinite(c) && c >= 0.0);
    if (r.status != gps_nmea::kNoFix) {
      require(std::isfinite(r.latitude_deg) && std::isfinite(r.longitude_deg));
    }
  }
  if (const auto t = gps_nmea::unix_time_s(f)) require(std::isfinite(*t));
  if (const auto v = gps_nmea::enu_velocity(f)) {
    require(std::isfinite(v->east_mps) && std::isfinite(v->north_mps));
  }
}

// A line as the board forwards it: the payload of a G frame to the host.
void checkCarriedInGFrame(std::string_view line) {
  if (line.size() > imu_board::kMaxPayloadLen) return;
  for (char c : line) {
    if (c < 0x20 || c > 0x7E) return;
  }
  char wire[imu_board::kMaxFrameLen + 8];
  const size_t n = imu_board::encodeFrame(wire, sizeof(wire), imu_board::kHostAddress,
                                          imu_board::kBoardAddress, 'G', line.data(),
                                          line.size(), true, true);
  require(n > 0);
  imu_board::FrameDecoder decoder;
  std::vector<imu_board::Frame> frames;
  decoder.feed(wire, n, frames);
  decoder.finish(frames);
  require(frames.size() == 1 && frames[0].code == 'G');
  require(frames[0].payload_view() == line);
}

struct Chain {
  explicit Chain(bool strict) : parser(options(strict)), stream(options(strict)) {}
  static gps_nmea::ParserOptions options(bool strict) {
    gps_nmea::ParserOptions o;
    o.require_checksum = strict;
    return o;
  }

  void feed(const char* data, size_t size, double stamp) {
    filter.feed(data, size, [&](const char* d, size_t n) {
      splitter.feed(d, n, [&](std::string_view frame) { onFrame(frame, stamp); });
      stream.feed(d, n, stamp, [&](const gps_nmea::Fix& f) {
        checkFix(f);
        ++stream_fixes;
      });
    });
  }

  void finish() {
    splitter.finish([&](std::string_view frame) { onFrame(frame, last_stamp); });
    assembler.flush([&](const gps_nmea::Fix& f) { onFix(f); });
    stream.finish([&](const gps_nmea::Fix& f) {
      checkFix(f);
      ++stream_fixes;
    });
  }

  void onFrame(std::string_view frame, double stamp) {
    last_stamp = stamp;
    require(!frame.empty() && frame[0] == '$');
    require(frame.size() <= gps_nmea::LineSplitter::kMaxFrameLength);
    std::string_view payload;
    if (gps_nmea::check_frame(frame, &payload) != gps_nmea::FrameStatus::kTooShort) {
      gps_nmea::Fields fields;
      gps_nmea::split_fields(payload, &fields);
      require(fields.count <= gps_nmea::Fields::kMax);
    }
    const gps_nmea::ParseOutcome outcome = parser.parse(frame, &sentence);
    ++outcomes[static_cast<size_t>(outcome)];
    if (outcome == gps_nmea::ParseOutcome::kDecoded) {
      assembler.add(sentence, stamp, [&](const gps_nmea::Fix& f) { onFix(f); });
    }
    checkCarriedInGFrame(frame);
  }

  void onFix(const gps_nmea::Fix& f) {
    checkFix(f);
    ++fixes;
  }

  void checkCounters() const {
    using gps_nmea::ParseOutcome;
    const gps_nmea::ParserCounters& c = parser.counters();
    auto count = [&](ParseOutcome o) { return outcomes[static_cast<size_t>(o)]; };
    uint64_t total = 0;
    for (uint64_t n : outcomes) total += n;
    require(c.frames == total);
    require(c.frames == splitter.counters().frames);
    require(c.decoded == count(ParseOutcome::kDecoded));
    require(c.too_short == count(ParseOutcome::kTooShort));
    require(c.bad_checksum == count(ParseOutcome::kBadChecksum));
    require(c.proprietary == count(ParseOutcome::kProprietary));
    require(c.unknown == count(ParseOutcome::kUnknown));
    require(c.malformed == count(ParseOutcome::kMalformed));
    require(c.no_checksum >= count(ParseOutcome::kChecksumMissing));
    require(assembler.counters().epochs == fixes);
    require(stream_fixes == fixes);
  }

  gps_nmea::CommentFilter filter;
  gps_nmea::LineSplitter splitter;
  gps_nmea::SentenceParser parser;
  gps_nmea::EpochAssembler assembler;
  gps_nmea::Sentence sentence;
  gps_nmea::NmeaStream stream;
  uint64_t outcomes[7] = {};
  uint64_t fixes = 0;
  uint64_t stream_fixes = 0;
  double last_stamp = 0.0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* bytes = reinterpret_cast<const char*>(data);
  // The first byte picks the read size (1..64 bytes) and, with its top bit,
  // require_checksum: one pass per input, every combination over the corpus.
  const uint8_t selector = size > 0 ? data[0] : 0;
  const size_t chunk = 1 + (selector & 0x3F);
  Chain chain((selector & 0x80) != 0);
  for (size_t i = 0; i < size; i += chunk) {
    const size_t n = i + chunk <= size ? chunk : size - i;
    chain.feed(bytes + i, n, 0.01 * static_cast<double>(i));
  }
  chain.finish();
  chain.checkCounters();
  return 0;
}
