// Frame encoder, D-frame writer, command helpers and the hand-typed command parser.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "imu_board_driver/command_parser.h"
#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"

using namespace imu_board;

namespace {
std::string str(const char* buf, size_t n) { return std::string(buf, n); }
}  // namespace

TEST(FrameEncoder, FramesWithAndWithoutChecksumAndCrlf) {
  char buf[64];
  size_t n = encodeFrame(buf, sizeof(buf), 'A', 'B', 'G', "12", 2, false, false);
  EXPECT_EQ(str(buf, n), "$ABG12*");
  EXPECT_EQ(buf[n], '\0');
  n = encodeFrame(buf, sizeof(buf), 'P', 'C', 'L', "hi", 2, true, true);
  const unsigned sum = 'P' ^ 'C' ^ 'L' ^ 'h' ^ 'i';
  char expected[32];
  std::snprintf(expected, sizeof(expected), "$PCLhi*%02X\r\n", sum);
  EXPECT_EQ(str(buf, n), expected);
}

TEST(FrameEncoder, RefusesOverflowAndBadPayload) {
  char buf[8];
  EXPECT_EQ(encodeFrame(buf, sizeof(buf), 'P', 'C', 'L', "1234", 4, false, false), 0u);  // 9 > 8
  EXPECT_EQ(encodeFrame(buf, sizeof(buf), 'P', 'C', 'L', "123", 3, false, false), 8u);  // exact fit
  char big[300];
  const std::string p241(241, 'a');
  EXPECT_EQ(encodeFrame(big, sizeof(big), 'P', 'C', 'L', p241.data(), 241, false, false), 0u);
  EXPECT_EQ(encodeFrame(big, sizeof(big), 'P', 'C', 'L', "a\nb", 3, false, false), 0u);
}

TEST(FrameEncoder, Commands) {
  char buf[32];
  EXPECT_EQ(str(buf, encodeRequest(buf, sizeof(buf), 1)), "$CPR1*");
  EXPECT_EQ(str(buf, encodeRequest(buf, sizeof(buf), 3)), "$CPR3*");
  EXPECT_EQ(encodeRequest(buf, sizeof(buf), 0), 0u);
  EXPECT_EQ(encodeRequest(buf, sizeof(buf), 4), 0u);
  EXPECT_EQ(str(buf, encodeGather(buf, sizeof(buf), 600)), "$CPG600*");
  EXPECT_EQ(str(buf, encodeGather(buf, sizeof(buf), 100000)), "$CPG100000*");
  EXPECT_EQ(encodeGather(buf, sizeof(buf), 0), 0u);
  EXPECT_EQ(encodeGather(buf, sizeof(buf), 100001), 0u);
  EXPECT_EQ(str(buf, encodeStreaming(buf, sizeof(buf), true)), "$CPS1*");
  EXPECT_EQ(str(buf, encodeStreaming(buf, sizeof(buf), false, false, true)), "$CPS0*\r\n");
}

TEST(DataFrameWriter, FormatsIntsAndFloats) {
  DataFrameWriter w;
  EXPECT_TRUE(w.addInt("ts", 4294967295LL));
  EXPECT_TRUE(w.addInt("ax", -3));
  EXPECT_TRUE(w.addInt("ay", 0));
  EXPECT_TRUE(w.addFloat("q1", 0.70710678, 4));
  EXPECT_TRUE(w.addFloat("q2", -0.00004, 4));   // rounds to zero: no "-0.0000"
  EXPECT_TRUE(w.addFloat("q3", -0.5, 2));
  EXPECT_TRUE(w.addFloat("latG", 53.91959683, 7));
  EXPECT_TRUE(w.addFloat("altG", 267.5f, 1));
  EXPECT_TRUE(w.addFloat("dop", 12.6, 0));
  EXPECT_TRUE(w.addInt("n", INT64_MIN));
  EXPECT_EQ(std::string(w.payload()),
            "ts:4294967295,ax:-3,ay:0,q1:0.7071,q2:0.0000,q3:-0.50,latG:53.9195968,altG:267.5,"
            "dop:13,n:-9223372036854775808,");
  EXPECT_TRUE(w.ok());
  EXPECT_FALSE(w.addFloat("x", NAN, 2));
  EXPECT_FALSE(w.ok());
  EXPECT_FALSE(w.addInt("y", 1));  // sticky until clear()
  w.clear();
  EXPECT_TRUE(w.addFloat("x", 1.0, 9));
  EXPECT_EQ(std::string(w.payload()), "x:1.000000000,");
  EXPECT_FALSE(w.addFloat("x", 1e12, 9));  // 1e21 units do not fit
}

TEST(DataFrameWriter, StopsAtPayloadLimit) {
  DataFrameWriter w;
  int added = 0;
  while (w.addInt("ax", -32768)) ++added;  // 10 bytes per pair
  EXPECT_EQ(added, 24);
  EXPECT_EQ(w.size(), 240u);
  char frame[300];
  EXPECT_EQ(w.encode(frame, sizeof(frame), 'P', 'C', false, false), 0u);  // !ok()
}

TEST(DataFrameWriter, EncodeDecodeRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> counts(-4096, 4095);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  FrameDecoder decoder;
  std::vector<Frame> frames;
  std::string stream;
  std::vector<std::vector<double>> sent;
  for (int k = 0; k < 500; ++k) {
    DataFrameWriter w;
    std::vector<double> v = {double(1000000 + 2500 * k), double(k & 0xFFFF), double(counts(rng)),
                             double(counts(rng)), double(counts(rng)),
                             std::round(unit(rng) * 1e4) / 1e4};
    w.addInt("ts", static_cast<int64_t>(v[0]));
    w.addInt("n", static_cast<int64_t>(v[1]));
    w.addInt("ax", static_cast<int64_t>(v[2]));
    w.addInt("gy", static_cast<int64_t>(v[3]));
    w.addInt("mz", static_cast<int64_t>(v[4]));
    w.addFloat("q1", v[5], 4);
    ASSERT_TRUE(w.ok());
    char buf[300];
    const size_t n = w.encode(buf, sizeof(buf), 'P', 'C', k % 2 == 0, k % 3 != 0);
    ASSERT_GT(n, 0u);
    stream.append(buf, n);
    sent.push_back(v);
  }
  decoder.feed(stream.data(), stream.size(), frames);
  decoder.finish(frames);
  ASSERT_EQ(frames.size(), sent.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    DataFields f;
    ASSERT_TRUE(decoder.parseData(frames[k], f));
    EXPECT_EQ(f.get(FieldId::ts), sent[k][0]);
    EXPECT_EQ(f.get(FieldId::n), sent[k][1]);
    EXPECT_EQ(f.get(FieldId::ax), sent[k][2]);
    EXPECT_EQ(f.get(FieldId::gy), sent[k][3]);
    EXPECT_EQ(f.get(FieldId::mz), sent[k][4]);
    EXPECT_NEAR(f.get(FieldId::q1), sent[k][5], 1e-12);
    EXPECT_EQ(frames[k].had_checksum, k % 2 == 0);
  }
  EXPECT_EQ(decoder.counters().frames_dropped, 0u);
  EXPECT_EQ(decoder.counters().samples_lost, 0u);
}

TEST(ParseCommand, AcceptsCommandsAndFrames) {
  struct Case {
    const char* text;
    char code;
    uint32_t arg;
  };
  char buf[32];
  const size_t n = encodeGather(buf, sizeof(buf), 600, true);
  const std::string with_sum(buf, n);
  std::string lower = with_sum;
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  lower = "$CPG600*" + lower.substr(lower.size() - 2);
  const Case cases[] = {{"R1", 'R', 1},          {"R2", 'R', 2},   {"R3", 'R', 3},
                        {"G1", 'G', 1},          {"G600", 'G', 600}, {"G100000", 'G', 100000},
                        {"S0", 'S', 0},          {"S1", 'S', 1},   {"  S1\r\n", 'S', 1},
                        {"$CPR1*", 'R', 1},      {"$CPS0*\r\n", 'S', 0},
                        {with_sum.c_str(), 'G', 600}, {lower.c_str(), 'G', 600}};
  for (const Case& c : cases) {
    Command cmd;
    std::string error;
    ASSERT_TRUE(parseCommand(c.text, cmd, error)) << c.text << ": " << error;
    EXPECT_EQ(cmd.code, c.code) << c.text;
    EXPECT_EQ(cmd.arg, c.arg) << c.text;
  }
  Command cmd{'G', 600};
  EXPECT_EQ(std::string(buf, encodeCommand(cmd, buf, sizeof(buf))), "$CPG600*");
}

TEST(ParseCommand, RefusesWithAMessage) {
  const char* bad[] = {"",        "R",      "R0",       "R4",        "r1",     "G0",
                       "G100001", "G-5",    "G6x",      "S2",        "D1",     "X",
                       "$PCR1*",  "$CPR1",  "$CPR1*0",  "$CPR1*ZZ",  "$CPR1*00", "$CP*",
                       "$C*",     "G 600",  "S01x"};
  for (const char* text : bad) {
    Command cmd;
    std::string error;
    EXPECT_FALSE(parseCommand(text, cmd, error)) << "accepted \"" << text << "\"";
    EXPECT_FALSE(error.empty()) << text;
  }
  Command cmd;
  std::string error;
  parseCommand("$CPR1*00", cmd, error);
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  parseCommand("G0", cmd, error);
  EXPECT_NE(error.find("1..100000"), std::string::npos) << error;
}
