// The emulation backend end to end on the host: EmuI2cBus (the firmware's side) over a
// byte link to SensorService (the sensor server's core), the drivers on top; malformed
// transactions refused by both sides.
#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "firmware/adxl345.h"
#include "firmware/bmp085.h"
#include "firmware/emu_i2c_bus.h"
#include "firmware/emu_link.h"
#include "sensor_service.h"

namespace firmware {
namespace {

// The link: bytes sent by the firmware go to the service at once; its answer (after an
// optional corruption) waits to be received.
class Loopback : public ByteLink, public Clock {
 public:
  explicit Loopback(model::SensorService& s) : service_(s) {}
  void send(const uint8_t* data, size_t n) override {
    std::vector<uint8_t> out;
    if (!silent) service_.receive(data, n, now_us * 1e-6, out);
    if (corrupt_next && !out.empty()) {
      out[out.size() - 1] ^= 0x5A;
      corrupt_next = false;
    }
    rx_.insert(rx_.end(), out.begin(), out.end());
  }
  int receive() override {
    if (rx_.empty()) return -1;
    const int b = rx_.front();
    rx_.pop_front();
    return b;
  }
  uint32_t micros() override { return static_cast<uint32_t>(now_us += 5); }
  uint64_t now_us = 0;
  bool silent = false, corrupt_next = false;

 private:
  model::SensorService& service_;
  std::deque<uint8_t> rx_;
};

model::ServiceConfig noSimulation() {
  model::ServiceConfig c;
  c.simulate = false;
  return c;
}

TEST(EmuLink, RequestAndResponseRoundTrip) {
  emu::Request r;
  r.op = emu::kOpWrite;
  r.seq = 7;
  r.addr = 0x53;
  r.reg = 0x2D;
  r.n = 2;
  r.data[0] = 0x08;
  r.data[1] = 0x00;
  uint8_t buf[emu::kMaxFrame];
  const size_t len = emu::encodeRequest(r, buf, sizeof buf);
  ASSERT_EQ(len, 9u);
  emu::RequestParser p;
  for (size_t i = 0; i + 1 < len; ++i) EXPECT_FALSE(p.feed(buf[i]));
  ASSERT_TRUE(p.feed(buf[len - 1]));
  EXPECT_EQ(p.frame().seq, 7);
  EXPECT_EQ(p.frame().data[0], 0x08);
  // Any flipped bit is caught by the CRC.
  for (size_t byte = 1; byte < len; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      uint8_t bad[emu::kMaxFrame];
      std::copy(buf, buf + len, bad);
      bad[byte] ^= static_cast<uint8_t>(1 << bit);
      emu::RequestParser q;
      bool got = false;
      for (size_t i = 0; i < len; ++i) got = q.feed(bad[i]) || got;
      EXPECT_FALSE(got) << "byte " << byte << " bit " << bit;
    }
  }
}

TEST(EmuLink, DriversOverTheLinkReadTheServedModels) {
  model::SensorService service(noSimulation());
  Loopback link(service);
  EmuI2cBus bus(link, link);
  Adxl345 a;
  ASSERT_EQ(a.init(bus), SensorState::kConfigured);
  service.accel.setCounts(-12, 34, 260);
  int16_t v[3];
  ASSERT_TRUE(a.read(bus, v));
  EXPECT_EQ(v[0], -12);
  EXPECT_EQ(v[2], 260);
  Bmp085 b;
  EXPECT_EQ(b.init(bus), SensorState::kConfigured);
  EXPECT_EQ(b.calibration().ac6, 23153u);
  EXPECT_GT(bus.busBits(), 0u);
}

TEST(EmuLink, SilencedChipIsNotFoundAndSilentServerTimesOut) {
  model::SensorService service(noSimulation());
  Loopback link(service);
  EmuI2cBus bus(link, link, 3000);
  ASSERT_TRUE(service.control("silence accel"));
  Adxl345 a;
  EXPECT_EQ(a.init(bus), SensorState::kNotFound);
  ASSERT_TRUE(service.control("answer accel"));
  EXPECT_EQ(a.init(bus), SensorState::kConfigured);
  link.silent = true;
  int16_t v[3];
  const uint64_t t0 = link.now_us;
  EXPECT_FALSE(a.read(bus, v));
  EXPECT_EQ(bus.counters().timeouts, 1u);
  EXPECT_GE(link.now_us - t0, 3000u);   // waited for the timeout ...
  EXPECT_LE(link.now_us - t0, 3100u);   // ... and not longer
  EXPECT_FALSE(service.control("silence radio"));
}

TEST(EmuLink, CorruptedResponseIsRefusedByTheFirmware) {
  model::SensorService service(noSimulation());
  Loopback link(service);
  EmuI2cBus bus(link, link, 2000);
  link.corrupt_next = true;
  uint8_t id = 0;
  EXPECT_EQ(bus.read(0x53, 0x00, &id, 1), I2cResult::kTimeout);
  EXPECT_EQ(bus.parserCounters().bad_crc, 1u);
  EXPECT_EQ(bus.read(0x53, 0x00, &id, 1), I2cResult::kOk);
  EXPECT_EQ(id, 0xE5);
}

TEST(EmuLink, MalformedRequestsAreRefusedByTheServer) {
  model::SensorService service(noSimulation());
  std::vector<uint8_t> out;
  // Bad CRC with an intact header: refused with the request's sequence number.
  const uint8_t bad_crc[] = {emu::kRequestSync, 'R', 9, 0x53, 0x00, 1, 0x00};
  service.receive(bad_crc, sizeof bad_crc, 0.0, out);
  emu::ResponseParser rp;
  bool got = false;
  for (uint8_t b : out) got = rp.feed(b) || got;
  ASSERT_TRUE(got);
  EXPECT_EQ(rp.frame().seq, 9);
  EXPECT_EQ(rp.frame().status, I2cResult::kBusError);
  // Unknown op, oversize length, noise: skipped or refused, never served.
  out.clear();
  const uint8_t junk[] = {emu::kRequestSync, 'X', 1, 2, 3, 4, 0xFF, 0x00, emu::kRequestSync, 'R', 2, 0x53, 0, 200, 1};
  service.receive(junk, sizeof junk, 0.0, out);
  EXPECT_EQ(service.counters().requests, 0u);
  EXPECT_GE(service.parserCounters().bad_header, 2u);
  // Every byte value in every position: no crash, and a valid request still works after.
  for (int i = 0; i < 20000; ++i) {
    const uint8_t b = static_cast<uint8_t>((i * 7919) ^ (i >> 3));
    service.receive(&b, 1, 0.0, out);
  }
  out.clear();
  emu::Request ok;
  ok.op = emu::kOpRead;
  ok.seq = 3;
  ok.addr = 0x77;
  ok.reg = 0xD0;
  ok.n = 1;
  uint8_t buf[emu::kMaxFrame];
  const size_t len = emu::encodeRequest(ok, buf, sizeof buf);
  const uint8_t flush[emu::kMaxFrame] = {};  // ends any frame the noise left open
  service.receive(flush, sizeof flush, 0.0, out);
  out.clear();
  service.receive(buf, len, 0.0, out);
  emu::ResponseParser rp2;
  got = false;
  for (uint8_t b : out) got = rp2.feed(b) || got;
  ASSERT_TRUE(got);
  EXPECT_EQ(rp2.frame().seq, 3);
  EXPECT_EQ(rp2.frame().data[0], 0x55);
}

TEST(EmuLink, SimulatedFlightFeedsPlausibleCounts) {
  model::ServiceConfig c;
  model::SensorService service(c);
  Loopback link(service);
  EmuI2cBus bus(link, link);
  Adxl345 a;
  ASSERT_EQ(a.init(bus), SensorState::kConfigured);
  int16_t v[3];
  ASSERT_TRUE(a.read(bus, v));
  // On the ground before take-off: about 1 g (256 counts) along z.
  EXPECT_NEAR(v[2], 256, 30);
  EXPECT_EQ(service.counters().samples, 1u);
}

}  // namespace
}  // namespace firmware
