// frame_dump on the protocol page's example session: one JSON line per frame, counters last.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {
std::vector<std::string> runFrameDump(const std::string& input, const std::string& options = "") {
  char path[] = "/tmp/test_frame_dump_XXXXXX";
  const int fd = mkstemp(path);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(write(fd, input.data(), input.size()), static_cast<ssize_t>(input.size()));
  close(fd);
  const std::string cmd = std::string(FRAME_DUMP_BIN) + " " + options + " " + path;
  FILE* p = popen(cmd.c_str(), "r");
  std::vector<std::string> lines;
  std::string line;
  int c;
  while ((c = fgetc(p)) != EOF) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += static_cast<char>(c);
    }
  }
  EXPECT_EQ(pclose(p), 0);
  unlink(path);
  return lines;
}
}  // namespace

TEST(FrameDump, ExampleSession) {
  const std::string session =
      "noise$PCL streaming 400Hz*\r\n"
      "$PCDts:1000250,n:1,ax:-3,ay:12,az:256,q1:0.5,foo:1,*\r\n"
      "$PCG$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65*\r\n"
      "$PCDts:1005250,n:3,*\r\n"
      "$PCEsaid \"no\" \\ twice*\r\n"
      "$PCDbroken";
  const auto lines = runFrameDump(session);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0], R"({"dst": "P", "src": "C", "code": "L", "text": " streaming 400Hz"})");
  EXPECT_EQ(lines[1],
            R"({"dst": "P", "src": "C", "code": "D", "fields": {"ts": 1000250, "n": 1, "ax": -3, "ay": 12, "az": 256, "q1": 0.5}})");
  EXPECT_EQ(lines[2],
            R"({"dst": "P", "src": "C", "code": "G", "text": "$GPGGA,085032.00,5355.17581,N,02730.04649,E,1,04,17.30,267.5,M,25.0,M,,*65"})");
  EXPECT_EQ(lines[4], R"({"dst": "P", "src": "C", "code": "E", "text": "said \"no\" \\ twice"})");
  const std::string& counters = lines[5];
  EXPECT_EQ(counters.rfind("{\"counters\": {", 0), 0u) << counters;
  EXPECT_NE(counters.find("\"frames_decoded\":5"), std::string::npos) << counters;
  EXPECT_NE(counters.find("\"truncated\":1"), std::string::npos) << counters;
  EXPECT_NE(counters.find("\"samples_lost\":1"), std::string::npos) << counters;
  EXPECT_NE(counters.find("\"unknown_fields\":1"), std::string::npos) << counters;
  EXPECT_NE(counters.find("\"bytes_skipped\":5"), std::string::npos) << counters;
}

TEST(FrameDump, DestinationOption) {
  const std::string capture = "$CPS1*\r\n$PCLok*\r\n";
  const auto host = runFrameDump(capture);
  ASSERT_EQ(host.size(), 2u);
  EXPECT_EQ(host[0], R"({"dst": "P", "src": "C", "code": "L", "text": "ok"})");
  EXPECT_NE(host[1].find("\"wrong_destination\":1"), std::string::npos) << host[1];
  const auto any = runFrameDump(capture, "--dst any");
  ASSERT_EQ(any.size(), 3u);
  EXPECT_EQ(any[0], R"({"dst": "C", "src": "P", "code": "S", "text": "1"})");
  const auto board = runFrameDump(capture, "--dst C");
  ASSERT_EQ(board.size(), 2u);
  EXPECT_EQ(board[0], any[0]);
}
