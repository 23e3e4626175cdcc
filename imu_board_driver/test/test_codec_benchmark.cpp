// Google Benchmark of the frame codec on a realistic board stream: 400 Hz raw frames
// (accelerometer + gyroscope every frame, magnetometer at 80 Hz, barometer at 30 Hz),
// one GPS sentence per second. Goal (issue 2): >= 2 million frames/s decoded and parsed.
// Run: devel/lib/imu_board_driver/imu_board_codec_benchmark [--benchmark_format=json]
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"

using namespace imu_board;

namespace {

constexpr int kFrames = 100000;

const std::string& stream400Hz() {
  static const std::string s = [] {
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0, 5);
    std::string out;
    char buf[300];
    for (int k = 0; k < kFrames; ++k) {
      DataFrameWriter w;
      w.addInt("ts", 1000000 + 2500LL * k);
      w.addInt("n", k & 0xFFFF);
      w.addInt("ax", static_cast<int>(noise(rng)));
      w.addInt("ay", static_cast<int>(noise(rng)));
      w.addInt("az", 256 + static_cast<int>(noise(rng)));
      w.addInt("gx", static_cast<int>(noise(rng)));
      w.addInt("gy", static_cast<int>(noise(rng)));
      w.addInt("gz", static_cast<int>(noise(rng)));
      if (k % 5 == 0) {
        w.addInt("mx", -183 + static_cast<int>(noise(rng)));
        w.addInt("my", 77);
        w.addInt("mz", -402);
      }
      if (k % 13 == 0) {
        w.addInt("p", 101325);
        w.addInt("t", 231);
      }
      out.append(buf, w.encode(buf, sizeof(buf), 'P', 'C', false, true));
      if (k % 400 == 0) {
        out += "$PCG$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65*\r\n";
      }
    }
    return out;
  }();
  return s;
}

void BM_Decode(benchmark::State& state) {
  const std::string& s = stream400Hz();
  std::vector<Frame> frames;
  frames.reserve(kFrames + kFrames / 400 + 1);
  for (auto _ : state) {
    FrameDecoder decoder;
    frames.clear();
    decoder.feed(s.data(), s.size(), frames);
    decoder.finish(frames);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(s.size()));
}
BENCHMARK(BM_Decode)->Unit(benchmark::kMillisecond);

void BM_DecodeAndParse(benchmark::State& state) {
  const std::string& s = stream400Hz();
  std::vector<Frame> frames;
  frames.reserve(kFrames + kFrames / 400 + 1);
  DataFields fields;
  double sum = 0;
  for (auto _ : state) {
    FrameDecoder decoder;
    frames.clear();
    // 4 KB reads, as from the serial port.
    for (size_t pos = 0; pos < s.size(); pos += 4096) {
      decoder.feed(s.data() + pos, std::min<size_t>(4096, s.size() - pos), frames);
    }
    decoder.finish(frames);
    for (const Frame& f : frames) {
      if (decoder.parseData(f, fields)) sum += fields.get(FieldId::az);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(s.size()));
}
BENCHMARK(BM_DecodeAndParse)->Unit(benchmark::kMillisecond);

void BM_EncodeRawFrame(benchmark::State& state) {
  char buf[300];
  int64_t k = 0;
  for (auto _ : state) {
    DataFrameWriter w;
    w.addInt("ts", 1000000 + 2500 * k);
    w.addInt("n", k & 0xFFFF);
    w.addInt("ax", -3);
    w.addInt("ay", 12);
    w.addInt("az", 256);
    w.addInt("gx", -21);
    w.addInt("gy", 4);
    w.addInt("gz", 9);
    benchmark::DoNotOptimize(w.encode(buf, sizeof(buf), 'P', 'C', true, true));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeRawFrame);

}  // namespace

BENCHMARK_MAIN();
