#include <gtest/gtest.h>

#include <cmath>

#include "ground_station/json.h"
#include "ground_station/state.h"

using namespace ground_station;

namespace {
// A state with every field filled and every bound reached.
State fullState() {
  State s;
  s.stamp_s = 1765000000.123;
  s.orientation = Quat{0.92387953, 0.0, 0.0, 0.38268343};  // yaw 45 deg
  s.accel_mps2 = Vec3{0.0, 0.0, 9.81};
  s.gyro_rads = Vec3{0.01, -0.02, 0.03};
  s.mag_t = Vec3{2.0e-5, 0.0, -4.5e-5};  // north along body x: ENU yaw 90 deg
  s.gps.time_utc_s = 12 * 3600 + 34 * 60 + 56.78;
  s.gps.lat_deg = 50.0614123;
  s.gps.lon_deg = 19.9366456;
  s.gps.alt_msl_m = 220.5;
  s.gps.sats = 9;
  s.gps.hdop = 1.2;
  s.gps.vdop = 1.8;
  s.gps.fix_quality = 1;
  s.gps.fix_mode = 3;
  s.gps.speed_mps = 15.2;
  s.gps.course_deg = 271.3;
  s.gps.status = "fix";
  s.gps_enu_m = Vec3{-1234.5, 678.9, 40.1};
  s.fused_enu_m = Vec3{-1233.0, 677.0, 39.5};
  s.baro_alt_m = 260.1;
  s.gps_alt_m = 259.0;
  s.fused_alt_m = 260.0;
  s.board.orientation = Quat{0.70710678, 0.0, 0.0, 0.70710678};  // yaw 90 deg
  s.board.raw_rpy_rad = Vec3{0.01, -0.02, 1.5};
  s.board.baro_alt_m = 258.25;
  s.board.lat_deg = 50.0614;
  s.board.lon_deg = 19.9366;
  s.board.alt_m = 300.5;
  s.board.velocity_enu_mps = Vec3{1.5, -2.25, 0.5};
  s.board.stamp_s = 1765000000.1;
  s.have_driver = true;
  s.driver_level = 1;
  s.driver_message = std::string(kMaxTextLength, 'm');
  for (std::size_t i = 0; i < kMaxCounters; ++i)
    s.driver_counters.emplace_back(std::string(kMaxKeyLength - 3, 'k') + std::to_string(100 + i),
                                   std::string(kMaxValueLength, '9'));
  s.recording = true;
  s.recording_file = std::string(kMaxTextLength, 'f');
  return s;
}

std::string field(const std::string& json, const std::string& after) {
  const auto p = json.find(after);
  if (p == std::string::npos) return "<missing " + after + ">";
  const auto e = json.find_first_of("}]", p + after.size());
  return json.substr(p + after.size(), e - p - after.size() + 1);
}
}  // namespace

TEST(State, EmptyStateHasEveryFieldNull) {
  const std::string j = encodeState(State{}, 0.0);
  EXPECT_EQ(j.rfind("{\"type\":\"state\",\"stamp\":0,", 0), 0u) << j;
  EXPECT_NE(j.find("\"orientation\":{\"q\":null,\"rpy_deg\":null}"), std::string::npos) << j;
  EXPECT_NE(j.find("\"raw_angles\":{\"rpy_deg\":null}"), std::string::npos);
  EXPECT_NE(j.find("\"gps\":{\"time_utc\":null,\"lat_deg\":null,\"lon_deg\":null,\"alt_msl_m\":null,\"sats\":null,"
                   "\"hdop\":null,\"vdop\":null,\"fix_quality\":null,\"fix_mode\":null,\"speed_mps\":null,"
                   "\"course_deg\":null,\"status\":null}"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"track\":{\"gps_enu_m\":null,\"fused_enu_m\":null}"), std::string::npos);
  EXPECT_NE(j.find("\"altitude\":{\"baro_m\":null,\"gps_m\":null,\"fused_m\":null}"), std::string::npos);
  EXPECT_NE(j.find("\"board\":{\"q\":null,\"rpy_deg\":null,\"raw_rpy_deg\":null,\"baro_alt_m\":null,"
                   "\"lat_deg\":null,\"lon_deg\":null,\"alt_m\":null,\"velocity_enu_mps\":null,\"stamp\":null}"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"driver\":{\"counters\":{},\"level\":null,\"message\":\"\"}"), std::string::npos);
  EXPECT_NE(j.find("\"recording\":{\"on\":false,\"file\":\"\"}}"), std::string::npos);
}

TEST(State, FullStateValues) {
  State s = fullState();
  s.driver_counters = {{"frames decoded", "1234"}, {"port", "/tmp/x"}, {"rate", "399.5"}, {"nan", "nan"}};
  const std::string j = encodeState(s, 0.0);
  EXPECT_EQ(field(j, "\"q\":"), "[0.92388,0,0,0.382683]");
  EXPECT_EQ(field(j, "\"orientation\":{\"q\":[0.92388,0,0,0.382683],\"rpy_deg\":"), "[0,0,45]");
  EXPECT_EQ(field(j, "\"raw_angles\":{\"rpy_deg\":"), "[0,0,90]");
  EXPECT_EQ(field(j, "\"mag_t\":"), "[2e-05,0,-4.5e-05]");
  EXPECT_NE(j.find("\"time_utc\":\"12:34:56.78\",\"lat_deg\":50.0614123,\"lon_deg\":19.9366456"), std::string::npos) << j;
  EXPECT_NE(j.find("\"sats\":9,\"hdop\":1.2,\"vdop\":1.8,\"fix_quality\":1,\"fix_mode\":3,\"speed_mps\":15.2,"
                   "\"course_deg\":271.3,\"status\":\"fix\""),
            std::string::npos);
  EXPECT_EQ(field(j, "\"gps_enu_m\":"), "[-1234.5,678.9,40.1]");
  // the board's own estimate beside the stack's, in degrees like it
  EXPECT_EQ(field(j, "\"board\":{\"q\":"), "[0.707107,0,0,0.707107]");
  EXPECT_EQ(field(j, "\"board\":{\"q\":[0.707107,0,0,0.707107],\"rpy_deg\":"), "[0,0,90]");
  EXPECT_EQ(field(j, "\"raw_rpy_deg\":"), "[0.57,-1.15,85.94]");
  EXPECT_NE(j.find("\"baro_alt_m\":258.25,\"lat_deg\":50.0614,\"lon_deg\":19.9366,\"alt_m\":300.5,"
                   "\"velocity_enu_mps\":[1.5,-2.25,0.5],\"stamp\":1765000000.1}"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find("\"counters\":{\"frames decoded\":1234,\"port\":\"/tmp/x\",\"rate\":399.5,\"nan\":\"nan\"}"),
            std::string::npos)
      << j;
  // the declination turns the magnetometer's yaw
  EXPECT_EQ(field(encodeState(s, 6.0 * M_PI / 180), "\"raw_angles\":{\"rpy_deg\":"), "[0,0,84]");
  // no magnetometer: roll and pitch still known
  s.mag_t.reset();
  EXPECT_EQ(field(encodeState(s, 0.0), "\"raw_angles\":{\"rpy_deg\":"), "[0,0,null]");
}

TEST(State, BoundedSizeAndValidJsonWithEveryBoundReached) {
  const std::string j = encodeState(fullState(), 0.0);
  // the bound README documents for one state message
  EXPECT_LT(j.size(), 16384u) << j.size();
  // only flat objects are parsed by the core; check the brackets balance and no raw control bytes
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const char c = j[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      ASSERT_GE(static_cast<unsigned char>(c), 0x20);
    } else if (c == '"') in_string = true;
    else if (c == '{' || c == '[') ++depth;
    else if (c == '}' || c == ']') --depth;
    ASSERT_GE(depth, 0);
  }
  EXPECT_EQ(depth, 0);
  EXPECT_FALSE(in_string);
}

TEST(State, TimeOfDay) {
  EXPECT_EQ(formatTimeOfDay(0.0), "00:00:00.00");
  EXPECT_EQ(formatTimeOfDay(86399.994), "23:59:59.99");
  EXPECT_EQ(formatTimeOfDay(86399.996), "00:00:00.00");  // rounds into the next day
  EXPECT_EQ(formatTimeOfDay(-1.0), "");
  EXPECT_EQ(formatTimeOfDay(NAN), "");
  EXPECT_EQ(formatTimeOfDay(90000.0), "");
}

TEST(State, TruncateKeepsUtf8Whole) {
  EXPECT_EQ(truncateUtf8("abc", 5), "abc");
  EXPECT_EQ(truncateUtf8("ab\xC3\xA9", 3), "ab");
  EXPECT_EQ(truncateUtf8("ab\xC3\xA9", 4), "ab\xC3\xA9");
}

TEST(State, ServerMessages) {
  EXPECT_EQ(encodeHello(false, 10), R"({"type":"hello","allow_commands":false,"rate_hz":10,"version":1})");
  EXPECT_EQ(encodeConsole("board", "error", "bad \"cmd\"", 12.5),
            R"({"type":"console","source":"board","level":"error","text":"bad \"cmd\"","stamp":12.5})");
  EXPECT_EQ(encodeCommandResult("R1", true, "sent $CPR1*"),
            R"({"type":"command_result","frame":"R1","ok":true,"message":"sent $CPR1*"})");
  EXPECT_EQ(encodeRecordResult(true, true, "m", "/x.bag"),
            R"({"type":"record_result","on":true,"ok":true,"message":"m","file":"/x.bag"})");
  EXPECT_EQ(encodeConsole("rosout", "warn", std::string(5000, 'x'), 0).size(),
            std::string(R"({"type":"console","source":"rosout","level":"warn","text":"","stamp":0})").size() +
                kMaxTextLength);
}

TEST(State, FrameConsoleAndCommandAnswer) {
  EXPECT_EQ(encodeFrame('D', "$PCDts:1,n:2,*", 3.25),
            R"({"type":"frame","code":"D","text":"$PCDts:1,n:2,*","stamp":3.25})");
  EXPECT_EQ(encodeCommandAnswer("R3", "$PCDts:1,x_c:524,*", 4.5),
            R"({"type":"command_answer","frame":"R3","text":"$PCDts:1,x_c:524,*","stamp":4.5})");
  EXPECT_EQ(encodeFrame('G', std::string(5000, 'g'), 0).size(),
            std::string(R"({"type":"frame","code":"G","text":"","stamp":0})").size() + kMaxTextLength);
}

TEST(State, WhichRequestAFrameAnswers) {
  const char* r3 = "ts:10,n:5,x:1,y:2,z:3,x_c:524,y_c:-100,z_c:1571,altP:212.5,";
  const char* r2 = "ts:10,n:5,q1:1,q2:0,q3:0,q4:0,altP:3,";
  const char* stream = "ts:10,n:5,ax:0,ay:0,az:256,gx:0,gy:0,gz:0,q1:1,q2:0,q3:0,q4:0,";
  EXPECT_EQ(answeredRequest(r3, 3), 3);
  EXPECT_EQ(answeredRequest(r2, 2), 2);
  EXPECT_EQ(answeredRequest(stream, 1), 1);
  // a streamed frame with the board's estimate is not the answer to R2/R3
  EXPECT_EQ(answeredRequest(stream, 2), 0);
  EXPECT_EQ(answeredRequest(stream, 3), 0);
  EXPECT_EQ(answeredRequest(r2, 3), 0);
  EXPECT_EQ(answeredRequest(r3, 1), 0);
  EXPECT_EQ(answeredRequest(r3, 0), 0);
  // names match whole: "max" is not "ax", "qx_c" not "x_c"
  EXPECT_EQ(answeredRequest("ts:1,max:3,qx_c:4,", 1), 0);
  EXPECT_EQ(answeredRequest("ts:1,max:3,qx_c:4,", 3), 0);
}

TEST(ClientMessages, RateIsClamped) {
  ClientMessage m;
  std::string e;
  ASSERT_TRUE(parseClientMessage(R"({"type":"rate","hz":25})", &m, &e)) << e;
  EXPECT_EQ(m.type, ClientMessage::Type::kRate);
  EXPECT_EQ(m.rate_hz, 25);
  ASSERT_TRUE(parseClientMessage(R"({"type":"rate","hz":1000})", &m, &e));
  EXPECT_EQ(m.rate_hz, kMaxRateHz);
  ASSERT_TRUE(parseClientMessage(R"({"type":"rate","hz":-3})", &m, &e));
  EXPECT_EQ(m.rate_hz, kMinRateHz);
  ASSERT_TRUE(parseClientMessage(R"({"type":"rate","hz":1e308})", &m, &e));
  EXPECT_EQ(m.rate_hz, kMaxRateHz);
  EXPECT_EQ(clampRateHz(NAN), kDefaultRateHz);
  EXPECT_FALSE(parseClientMessage(R"({"type":"rate","hz":"10"})", &m, &e));
}

TEST(ClientMessages, CommandAndRecord) {
  ClientMessage m;
  std::string e;
  ASSERT_TRUE(parseClientMessage(R"({"type":"command","frame":"G600"})", &m, &e));
  EXPECT_EQ(m.type, ClientMessage::Type::kCommand);
  EXPECT_EQ(m.frame, "G600");
  EXPECT_FALSE(parseClientMessage(R"({"type":"command","frame":1})", &m, &e));
  EXPECT_FALSE(parseClientMessage("{\"type\":\"command\",\"frame\":\"" + std::string(65, 'R') + "\"}", &m, &e));
  ASSERT_TRUE(parseClientMessage(R"({"type":"record","on":true})", &m, &e));
  EXPECT_EQ(m.type, ClientMessage::Type::kRecord);
  EXPECT_TRUE(m.record_on);
  EXPECT_FALSE(parseClientMessage(R"({"type":"record","on":1})", &m, &e));
  EXPECT_FALSE(parseClientMessage(R"({"type":"reboot"})", &m, &e));
  EXPECT_FALSE(parseClientMessage(R"({"hz":3})", &m, &e));
  EXPECT_FALSE(parseClientMessage("{\"type\":\"rate\",\"hz\":1,\"pad\":\"" + std::string(4100, ' ') + "\"}", &m, &e));
  EXPECT_EQ(e, "message too large");
}
