// Google Benchmark: NMEA sentences parsed per second on a realistic mix (the real
// receivers' logs in ../shared/data/nmea when present, else a built-in cycle of a
// u-blox-like receiver). Not a test: run build/<dir>/devel/lib/gps_nmea_bridge/gps_nmea_bench.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "../test/data_dir.h"
#include "gps_nmea_bridge/log_reader.h"
#include "gps_nmea_bridge/nmea_stream.h"

namespace {

const char* const kBuiltInCycle =
    "$GNRMC,171926.00,A,4404.14063,N,12118.85478,W,0.117,,180315,,,A*76\r\n"
    "$GNVTG,,T,,M,0.117,N,0.216,K,A*3F\r\n"
    "$GNGGA,171926.00,4404.14063,N,12118.85478,W,1,12,0.91,1147.2,M,-21.3,M,,*44\r\n"
    "$GNGSA,A,3,01,11,31,14,22,32,04,25,03,,,,1.56,0.91,1.27*15\r\n"
    "$GNGSA,A,3,67,83,76,82,68,,,,,,,,1.56,0.91,1.27*1D\r\n"
    "$GPGSV,4,1,13,01,53,280,36,03,29,301,24,04,55,223,37,08,38,166,16*7C\r\n"
    "$GPGSV,4,2,13,11,40,245,29,12,05,034,,14,43,055,30,17,06,324,*74\r\n"
    "$GLGSV,3,1,10,66,37,078,27,67,62,349,26,68,20,296,25,75,04,018,*6E\r\n"
    "$GNGLL,4404.14066,N,12118.85481,W,171925.00,A,A*66\r\n";

// All the real logs, comments removed, concatenated.
std::string realistic_stream(std::size_t* sentences) {
  std::string out;
  const std::string dir = data_dir() + "/nmea/";
  for (const char* name : {"gpsd/neo-m8n.log", "gpsd/skytraq-fix.log", "gpsd/ublox-lea-5h.log",
                           "gpsd/venus634lp.log", "gpsd/magellan-ec10.log",
                           "gpsd/gp-320fw-2019-04-07-coldboot.log", "nmea_navsat_driver/nmea.log"}) {
    std::string content, error;
    if (!gps_nmea::read_file(dir + name, &content, &error)) continue;
    gps_nmea::CommentFilter filter;
    filter.feed(content.data(), content.size(),
                [&](const char* p, std::size_t n) { out.append(p, n); });
  }
  if (out.empty()) {
    for (int i = 0; i < 50; ++i) out += kBuiltInCycle;
  }
  gps_nmea::LineSplitter splitter;
  *sentences = 0;
  splitter.feed(out.data(), out.size(), [&](std::string_view) { ++*sentences; });
  return out;
}

// Splitter + checksum + field decoding: "sentences parsed".
void BM_ParseSentences(benchmark::State& state) {
  std::size_t sentences = 0;
  const std::string stream = realistic_stream(&sentences);
  gps_nmea::LineSplitter splitter;
  gps_nmea::SentenceParser parser;
  gps_nmea::Sentence sentence;
  std::size_t decoded = 0;
  for (auto _ : state) {
    splitter.feed(stream.data(), stream.size(), [&](std::string_view frame) {
      decoded += parser.parse(frame, &sentence) == gps_nmea::ParseOutcome::kDecoded;
    });
    benchmark::DoNotOptimize(decoded);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * sentences));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
  state.counters["sentences_per_pass"] = static_cast<double>(sentences);
}
BENCHMARK(BM_ParseSentences);

// The full chain including epoch assembly (what the node does per byte).
void BM_ParseAndAssemble(benchmark::State& state) {
  std::size_t sentences = 0;
  const std::string stream = realistic_stream(&sentences);
  gps_nmea::NmeaStream nmea;
  std::size_t fixes = 0;
  for (auto _ : state) {
    nmea.feed(stream.data(), stream.size(), 0.0, [&](const gps_nmea::Fix&) { ++fixes; });
    benchmark::DoNotOptimize(fixes);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * sentences));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_ParseAndAssemble);

}  // namespace

BENCHMARK_MAIN();
