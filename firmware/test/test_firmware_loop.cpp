// The firmware's loop on the host against the chips' register models: the protocol as
// board-protocol.md says (decoded by the driver's own FrameDecoder), the status field,
// E frames for missing sensors and bad commands while streaming goes on, the filters.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "firmware/board_loop.h"
#include "imu_board_driver/frame_decoder.h"
#include "model_fixture.h"

namespace firmware {
namespace {

class CaptureSink : public FrameSink {
 public:
  void write(const char* data, size_t n) override { text.append(data, n); }
  std::string text;
};

std::string statusOf(const imu_board::Frame& f) {
  const std::string p = f.payload_view().data();
  const size_t at = p.find("st:");
  return at == std::string::npos ? "" : p.substr(at + 3, 6);
}

struct Board {
  test::Chips chips;
  CaptureSink sink;
  BoardLoop loop;
  imu_board::FrameDecoder decoder;
  uint32_t now_us = 1000;

  explicit Board(const BoardConfig& c = BoardConfig()) : loop(chips.bus, chips.clock, sink, c) {
    chips.accel.setCounts(0, 0, 256);
    chips.mag.setFieldGauss(0.0, 0.2, -0.4);  // north along y: the board faces east (ENU yaw 0)
    chips.baro.setTrue(231, 101325);
  }
  void start() { loop.start(now_us); }
  // n steps at 400 Hz; the chips' clock follows.
  void run(int n) {
    for (int i = 0; i < n; ++i) {
      now_us += 2500;
      chips.bus.now_us = now_us;
      loop.step(now_us);
    }
  }
  void command(const std::string& text) {
    for (char c : text) loop.receive(c, now_us);
  }
  // Frames written since the last call.
  std::vector<imu_board::Frame> frames() {
    std::vector<imu_board::Frame> out;
    decoder.feed(sink.text.data(), sink.text.size(), out);
    sink.text.clear();
    return out;
  }
};

int count(const std::vector<imu_board::Frame>& fs, char code) {
  int n = 0;
  for (const auto& f : fs) n += f.code == code;
  return n;
}

TEST(BoardLoop, StreamsRawFramesWithTsNStatusAndTheSlowerSensors) {
  Board b;
  b.start();
  b.run(400);  // one second
  const auto fs = b.frames();
  EXPECT_EQ(b.decoder.counters().frames_dropped, 0u);
  EXPECT_EQ(b.decoder.counters().bad_checksum, 0u);
  int data = 0, mag = 0, baro = 0, quat = 0, status = 0;
  for (const auto& f : fs) {
    if (f.code != 'D') continue;
    imu_board::DataFields d;
    ASSERT_TRUE(b.decoder.parseData(f, d));
    ++data;
    EXPECT_TRUE(d.has(imu_board::FieldId::ts) && d.has(imu_board::FieldId::n) && d.has(imu_board::FieldId::az));
    EXPECT_EQ(d.get(imu_board::FieldId::n), data);
    mag += d.has(imu_board::FieldId::mx);
    baro += d.has(imu_board::FieldId::p);
    quat += d.has(imu_board::FieldId::q1);
    if (!statusOf(f).empty()) ++status;
    if (d.has(imu_board::FieldId::p)) {
      EXPECT_NEAR(d.get(imu_board::FieldId::p), 101325, 2);
      EXPECT_EQ(d.get(imu_board::FieldId::t), 231);
    }
  }
  EXPECT_EQ(data, 400);
  EXPECT_EQ(b.decoder.counters().samples_lost, 0u);
  EXPECT_NEAR(mag, 75, 3);     // the magnetometer at its 75 Hz
  EXPECT_NEAR(baro, 36, 4);    // 25.5 ms pressure conversions (+ a temperature a second)
  EXPECT_EQ(quat, 100);        // q1..q4 in every 4th frame
  EXPECT_GE(status, 2);        // at the start, on change, then once a second
  EXPECT_EQ(b.loop.status(), std::string("555500"));
}

TEST(BoardLoop, MissingSensorIsReportedAndStreamingGoesOn) {
  Board b;
  b.chips.baro.present = false;
  b.start();
  auto fs = b.frames();
  ASSERT_GE(count(fs, 'E'), 1);
  bool said = false;
  for (const auto& f : fs) said = said || (f.code == 'E' && std::string(f.payload) == "BMP085 not found");
  EXPECT_TRUE(said);
  b.run(100);
  fs = b.frames();
  EXPECT_EQ(count(fs, 'D'), 100);
  EXPECT_EQ(std::string(b.loop.status()).substr(0, 4), "555B");
  // It comes back: probed again within the reprobe period (1 s).
  b.chips.baro.present = true;
  b.run(400 + 20);
  EXPECT_EQ(std::string(b.loop.status()).substr(0, 4), "5555");
  // A working sensor that stops answering: error within one of its reads.
  b.frames();
  b.chips.mag.present = false;
  b.run(8);
  fs = b.frames();
  EXPECT_EQ(b.loop.status()[1], 'A');  // it answered before: an error, not absent
  bool mag_error = false, status_sent = false;
  for (const auto& f : fs) {
    mag_error = mag_error || (f.code == 'E' && std::string(f.payload) == "HMC5883L error");
    status_sent = status_sent || statusOf(f) == "5A5500";
  }
  EXPECT_TRUE(mag_error);
  EXPECT_TRUE(status_sent);  // a change is sent at once
}

TEST(BoardLoop, CommandsStartStopRequestGatherAndBadOnes) {
  Board b;
  b.start();
  b.run(1200);  // 3 s: the altitude reference has averaged
  b.frames();
  b.command("$CPS0*\r\n");
  b.run(10);
  auto fs = b.frames();
  EXPECT_EQ(count(fs, 'D'), 0);
  EXPECT_FALSE(b.loop.streaming());
  // R1/R2/R3 while stopped: one frame each.
  b.command("$CPR1*\r\n$CPR2*\r\n$CPR3*\r\n");
  b.run(1);
  fs = b.frames();
  ASSERT_EQ(count(fs, 'D'), 3);
  imu_board::DataFields d1, d2, d3;
  std::vector<const imu_board::Frame*> ds;
  for (const auto& f : fs)
    if (f.code == 'D') ds.push_back(&f);
  b.decoder.parseData(*ds[0], d1);
  b.decoder.parseData(*ds[1], d2);
  b.decoder.parseData(*ds[2], d3);
  EXPECT_TRUE(d1.has(imu_board::FieldId::mx) && d1.has(imu_board::FieldId::p));
  EXPECT_TRUE(d2.has(imu_board::FieldId::q1) && d2.has(imu_board::FieldId::q4) && d2.has(imu_board::FieldId::altP));
  EXPECT_TRUE(d3.has(imu_board::FieldId::x) && d3.has(imu_board::FieldId::z_c) && d3.has(imu_board::FieldId::altP));
  // altP: 101325 Pa against QNH 101325 is about 0 m.
  EXPECT_NEAR(d2.get(imu_board::FieldId::altP), 0.0, 1.0);
  // G10: ten raw frames at 100 Hz, then "gather done".
  b.command("$CPG10*\r\n");
  b.run(41);
  fs = b.frames();
  EXPECT_EQ(count(fs, 'D'), 10);
  bool done = false;
  for (const auto& f : fs) done = done || (f.code == 'L' && std::string(f.payload) == "gather done");
  EXPECT_TRUE(done);
  // Outside the protocol: an E frame each, streaming unaffected.
  b.command("$CPS1*\r\n");
  b.command("$CPX9*\r\n$CPG0*\r\n$CPR1*00\r\n");
  b.run(20);
  fs = b.frames();
  EXPECT_EQ(count(fs, 'E'), 3);
  EXPECT_EQ(count(fs, 'D'), 20);
}

TEST(BoardLoop, OnBoardFiltersConvergeToTheBoardsAttitude) {
  for (FilterKind k : {FilterKind::kMahony, FilterKind::kDecoupled}) {
    BoardConfig c;
    c.filter = k;
    Board b(c);
    // Rolled 30 degrees: gravity in y and z.
    const double roll = 30.0 * M_PI / 180.0;
    b.chips.accel.setCounts(0, std::lround(256 * std::sin(roll)), std::lround(256 * std::cos(roll)));
    b.start();
    b.run(400 * 60);
    b.frames();
    b.command("$CPR3*\r\n");
    b.run(1);
    for (const auto& f : b.frames()) {
      imu_board::DataFields d;
      if (f.code != 'D' || !b.decoder.parseData(f, d) || !d.has(imu_board::FieldId::x_c)) continue;
      EXPECT_NEAR(d.get(imu_board::FieldId::x), 524, 5) << int(k);    // mrad, from the accelerometer
      EXPECT_NEAR(d.get(imu_board::FieldId::x_c), 524, 20) << int(k); // filtered
      EXPECT_NEAR(d.get(imu_board::FieldId::y_c), 0, 20) << int(k);
    }
  }
}

}  // namespace
}  // namespace firmware
