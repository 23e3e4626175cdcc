// Real GPS receivers' output (../shared/data/nmea) carried in G frames, as the board
// forwards it: every sentence must come out of the decoder verbatim, with or without
// frame checksums and CR LF, interleaved with data frames.
#include <gtest/gtest.h>

#include <cstdlib>
#include <dirent.h>
#include <fstream>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env && *env ? env : IMU_STACK_DATA_DIR;
}

std::vector<std::string> nmeaFiles(const std::string& dir) {
  std::vector<std::string> files;
  if (DIR* d = opendir((dir + "/nmea/gpsd").c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".log") == 0) {
        files.push_back(dir + "/nmea/gpsd/" + name);
      }
    }
    closedir(d);
  }
  files.push_back(dir + "/nmea/nmea_navsat_driver/nmea.log");
  return files;
}

// A line the board can forward in one frame: printable, no '$' but the first, fits.
bool forwardable(const std::string& line) {
  if (line.empty() || line.size() > imu_board::kMaxPayloadLen) return false;
  for (size_t i = 0; i < line.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(line[i]);
    if (c < 0x20 || c > 0x7E || (c == '$' && i > 0)) return false;
  }
  return true;
}

}  // namespace

TEST(RealNmea, SentencesSurviveGFrames) {
  const std::string dir = dataDir();
  std::vector<std::string> sentences;
  size_t unforwardable = 0;
  for (const std::string& path : nmeaFiles(dir)) {
    std::ifstream in(path, std::ios::binary);
    if (!in) continue;
    std::string line;
    while (std::getline(in, line)) {
      while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
      if (line.empty() || line[0] == '#') continue;  // gpsd metadata
      if (forwardable(line)) sentences.push_back(line); else ++unforwardable;
    }
  }
  if (sentences.empty()) GTEST_SKIP() << "no NMEA captures under " << dir << "/nmea (set IMU_STACK_DATA_DIR)";
  ASSERT_GT(sentences.size(), 500u);

  std::string stream;
  char buf[300];
  for (size_t i = 0; i < sentences.size(); ++i) {
    const size_t n = imu_board::encodeFrame(buf, sizeof(buf), 'P', 'C', 'G', sentences[i].data(),
                                            sentences[i].size(), i % 3 == 0, i % 5 != 0);
    ASSERT_GT(n, 0u) << sentences[i];
    stream.append(buf, n);
    stream += "$PCDts:" + std::to_string(1000 + i) + ",ax:1,*";
    if (i % 7 != 0) stream += "\r\n";
  }
  imu_board::FrameDecoder decoder;
  std::vector<imu_board::Frame> frames;
  decoder.feed(stream.data(), stream.size(), frames);
  decoder.finish(frames);
  std::vector<std::string> got;
  for (const auto& f : frames) {
    if (f.code == 'G') got.emplace_back(f.payload_view());
  }
  EXPECT_EQ(decoder.counters().frames_dropped, 0u);
  EXPECT_EQ(frames.size(), 2 * sentences.size());
  ASSERT_EQ(got.size(), sentences.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], sentences[i]) << i;
  std::printf("  [nmea] %zu real sentences carried verbatim, %zu lines not forwardable\n",
              sentences.size(), unforwardable);
}
