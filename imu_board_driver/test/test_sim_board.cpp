// The virtual board's serial stream, decoded with the driver's own decoder: rates of
// each sensor, counters and their wrap, determinism (the unit's errors, the run's noise),
// commands, faults, the output queue.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"
#include "imu_board_driver/sim/sim_options.h"
#include "imu_board_driver/sim/simulated_board.h"

using namespace imu_board;
using namespace imu_board::sim;

namespace {

struct Capture {
  std::string bytes;
  std::vector<Frame> frames;
  std::vector<DataFields> data;  // of the D frames, in order
  DecoderCounters counters;
};

// Runs the board to t_end_s in steps of step_s, decoding everything it writes.
Capture run(SimulatedBoard& board, double t_end_s, double step_s = 0.01,
            const std::vector<std::pair<double, std::string>>& commands = {}) {
  Capture c;
  OutputQueue q;
  size_t next_cmd = 0;
  const long steps = std::lround(t_end_s / step_s);
  for (long i = 0; i <= steps + 1; ++i) {
    const double t = std::min(i * step_s, t_end_s);
    while (next_cmd < commands.size() && commands[next_cmd].first <= t + 1e-9) {
      board.receive(commands[next_cmd].second.data(), commands[next_cmd].second.size());
      ++next_cmd;
    }
    board.runUntil(t, q);
    c.bytes.append(q.data(), q.size());
    q.consume(q.size());
  }
  FrameDecoder dec;
  dec.feed(c.bytes.data(), c.bytes.size(), c.frames);
  dec.finish(c.frames);
  for (const Frame& f : c.frames) {
    if (f.code != 'D') continue;
    DataFields d;
    dec.parseData(f, d);
    c.data.push_back(d);
  }
  c.counters = dec.counters();
  return c;
}

int countWith(const Capture& c, FieldId id) {
  int n = 0;
  for (const DataFields& d : c.data) n += d.has(id);
  return n;
}

std::vector<std::string> gpsSentences(const Capture& c) {
  std::vector<std::string> out;
  for (const Frame& f : c.frames)
    if (f.code == 'G') out.emplace_back(f.payload_view());
  return out;
}

std::string cmd(const char* text) {  // a host command frame, e.g. "S0" -> "$CPS0*"
  return std::string("$CP") + text + "*\r\n";
}

}  // namespace

TEST(SimulatedBoard, RatesOfEverySensor) {
  SimulatedBoardConfig cfg;
  SimulatedBoard board(cfg);
  Capture c = run(board, 10.0 - 1e-6);
  EXPECT_EQ(c.counters.frames_dropped, 0u);
  EXPECT_EQ(c.counters.bytes_skipped, 0u);
  ASSERT_EQ(c.data.size(), 4000u);  // 400 Hz for 10 s
  EXPECT_EQ(countWith(c, FieldId::ax), 4000);
  EXPECT_EQ(countWith(c, FieldId::gz), 4000);
  EXPECT_NEAR(countWith(c, FieldId::mx), 750, 1);  // 75 Hz
  EXPECT_NEAR(countWith(c, FieldId::p), 300, 1);   // 30 Hz
  EXPECT_EQ(countWith(c, FieldId::t), countWith(c, FieldId::p));
  std::vector<std::string> g = gpsSentences(c);
  int gga = 0;
  for (const std::string& s : g) gga += s.rfind("$GPGGA", 0) == 0;
  EXPECT_EQ(gga, 10);  // 1 Hz
  // Venus order: GGA, GSA, GSV..., RMC, VTG
  ASSERT_GE(g.size(), 7u);
  EXPECT_EQ(g[0].substr(0, 6), "$GPGGA");
  EXPECT_EQ(g[1].substr(0, 6), "$GPGSA");
  EXPECT_EQ(g[2].substr(0, 6), "$GPGSV");
  EXPECT_EQ(g[g.size() / 10 - 2].substr(0, 6), "$GPRMC");
  EXPECT_EQ(g[g.size() / 10 - 1].substr(0, 6), "$GPVTG");
  // ts every 2500 us, n counting up by one
  for (size_t i = 1; i < c.data.size(); ++i) {
    ASSERT_EQ(c.data[i].get(FieldId::ts) - c.data[i - 1].get(FieldId::ts), 2500.0);
    ASSERT_EQ(c.data[i].get(FieldId::n), c.data[i - 1].get(FieldId::n) + 1);
  }
  for (const Frame& f : c.frames) EXPECT_TRUE(f.had_checksum);
}

TEST(SimulatedBoard, AtRestAzIsAboutPlus256) {
  SimulatedBoard board{SimulatedBoardConfig()};
  Capture c = run(board, 2.0);
  double sum = 0;
  for (const DataFields& d : c.data) sum += d.get(FieldId::az);
  EXPECT_NEAR(sum / c.data.size(), 256.0, 12.0);
}

TEST(SimulatedBoard, TenTimesTheRate) {
  SimulatedBoardConfig cfg;
  cfg.imu_rate_hz = 4000;
  SimulatedBoard board(cfg);
  Capture c = run(board, 1.0 - 1e-6, 0.002);
  ASSERT_EQ(c.data.size(), 4000u);
  EXPECT_EQ(c.counters.frames_dropped, 0u);
  EXPECT_EQ(c.data[1].get(FieldId::ts) - c.data[0].get(FieldId::ts), 250.0);
  EXPECT_NEAR(countWith(c, FieldId::mx), 75, 1);
}

TEST(SimulatedBoard, CountersWrap) {
  SimulatedBoardConfig cfg;
  cfg.line.n_start = 65530;
  cfg.line.ts_start_us = 4294967295u - 5000u;
  SimulatedBoard board(cfg);
  Capture c = run(board, 0.05);
  ASSERT_GT(c.data.size(), 10u);
  EXPECT_EQ(c.data[0].get(FieldId::n), 65531);
  EXPECT_EQ(c.data[5].get(FieldId::n), 0);  // 65536 wraps to 0
  EXPECT_EQ(c.data[6].get(FieldId::n), 1);
  EXPECT_EQ(c.data[2].get(FieldId::ts), 4294967295.0 - 5000 + 5000);
  EXPECT_EQ(c.data[3].get(FieldId::ts), 2500 - 1);  // wrapped at 2^32
  EXPECT_EQ(c.counters.samples_lost, 0u);
}

TEST(SimulatedBoard, SameSeedSameBytesOtherSeedOtherBytes) {
  SimulatedBoardConfig cfg;
  cfg.line.seed = 5;
  SimulatedBoard a(cfg), b(cfg);
  cfg.line.seed = 6;
  SimulatedBoard c(cfg);
  Capture ca = run(a, 3.0, 0.01), cb = run(b, 3.0, 0.037), cc = run(c, 3.0);
  EXPECT_TRUE(ca.bytes == cb.bytes);  // independent of how the time is sliced
  EXPECT_GT(ca.bytes.size(), 50000u);
  EXPECT_FALSE(ca.bytes == cc.bytes);
}

std::string truthYaml(const SimulatedBoard& board) {
  std::ostringstream o;
  board.truthCalibration().writeYaml(o);
  return o.str();
}

// `unit` is the hardware (its sensor errors, hence its calibration), `seed` the run.
TEST(SimulatedBoard, UnitFixesTheSensorErrorsSeedTheRun) {
  SimulatedBoardConfig cfg;
  cfg.line.seed = 5;
  SimulatedBoard a(cfg);
  cfg.line.seed = 6;
  SimulatedBoard b(cfg);
  cfg.line.seed = 5;
  cfg.unit = 2;
  SimulatedBoard c(cfg);
  EXPECT_EQ(truthYaml(a), truthYaml(b));  // same unit: one calibration for every run
  EXPECT_NE(truthYaml(a), truthYaml(c));
  Capture ca = run(a, 3.0), cb = run(b, 3.0), cc = run(c, 3.0);
  EXPECT_FALSE(ca.bytes == cb.bytes);
  EXPECT_FALSE(ca.bytes == cc.bytes);
  // the GPS belongs to the run: the same seed on another unit gives the same sentences
  std::vector<std::string> ga = gpsSentences(ca);
  EXPECT_GE(ga.size(), 7u);
  EXPECT_EQ(ga, gpsSentences(cc));
  EXPECT_NE(ga, gpsSentences(cb));
}

TEST(VirtualBoardOptions, UnitIsANonNegativeIntegerDefaultOne) {
  VirtualBoardOptions o;
  EXPECT_EQ(o.get("unit"), "1");
  bool listed = false;
  for (const auto& i : VirtualBoardOptions::table()) listed |= std::string(i.name) == "unit";
  EXPECT_TRUE(listed);
  std::string error;
  ASSERT_TRUE(o.set("unit", "7", error)) << error;
  EXPECT_EQ(o.sim.unit, 7u);
  EXPECT_EQ(o.get("unit"), "7");
  EXPECT_EQ(o.get("seed"), "1");  // independent of the seed
  for (const char* bad : {"-1", "2.5", "x", ""}) {
    error.clear();
    EXPECT_FALSE(o.set("unit", bad, error)) << bad;
    EXPECT_NE(error.find("unit"), std::string::npos) << error;
  }
  EXPECT_EQ(o.sim.unit, 7u);
}

TEST(SimulatedBoard, FaultsAppearWhereConfigured) {
  SimulatedBoardConfig cfg;
  std::string error;
  ASSERT_TRUE(cfg.line.faults.parse("garbage@1:5000, drop@2:10, truncate@3:5, wrongbaud@4:0.5", error)) << error;
  SimulatedBoard board(cfg);
  Capture c = run(board, 6.0);
  EXPECT_EQ(board.counters().garbage_bytes, 5000u);
  EXPECT_EQ(board.counters().dropped_by_fault, 10u);
  EXPECT_EQ(board.counters().truncated_by_fault, 5u);
  EXPECT_NEAR(static_cast<double>(board.counters().garbled_by_fault), 0.5 * 400 + 0.5 * 7, 15);
  EXPECT_GT(c.counters.bytes_skipped, 1000u);
  EXPECT_GE(c.counters.truncated, 5u);
  // every intact D frame decodes: all but dropped, truncated and garbled ones, and the
  // few that random garbage can interrupt
  const uint64_t produced = board.counters().data_frames;
  const uint64_t lost = 10 + 5 + board.counters().garbled_by_fault;
  EXPECT_LE(c.data.size(), produced - 10 - 5);
  EXPECT_GE(c.data.size() + 4, produced - lost);
  EXPECT_GE(c.counters.samples_lost, 10u + 5u);
  // the gap in n is where the drop was: board time 2 s = sample 800
  bool gap_at_drop = false;
  for (size_t i = 1; i < c.data.size(); ++i)
    if (c.data[i].get(FieldId::n) - c.data[i - 1].get(FieldId::n) == 11 && std::fabs(c.data[i].get(FieldId::ts) - (1e6 + 2e6 + 10 * 2500)) < 1)
      gap_at_drop = true;
  EXPECT_TRUE(gap_at_drop);
}

TEST(FaultPlan, ParsesAndRejects) {
  FaultPlan p;
  std::string e;
  EXPECT_TRUE(p.parse("disconnect@60:3; garbage@20:1000000 drop@30:50", e)) << e;
  ASSERT_EQ(p.faults.size(), 3u);
  EXPECT_EQ(p.faults[0].kind, Fault::Kind::kGarbage);  // sorted by time
  EXPECT_EQ(p.faults[2].kind, Fault::Kind::kDisconnect);
  EXPECT_FALSE(p.parse("explode@1:2", e));
  EXPECT_NE(e.find("unknown kind"), std::string::npos);
  EXPECT_FALSE(p.parse("drop@x:2", e));
  EXPECT_FALSE(p.parse("drop@1:-2", e));
  EXPECT_TRUE(p.parse("", e));
  EXPECT_TRUE(p.faults.empty());
}

TEST(SimulatedBoard, AnswersCommands) {
  SimulatedBoardConfig cfg;
  SimulatedBoard board(cfg);
  Capture c = run(board, 3.0, 0.01,
                  {{0.5, cmd("S0")}, {1.0, cmd("R1")}, {1.2, cmd("R2")}, {1.4, cmd("R3")},
                   {1.6, cmd("G10")}, {2.0, cmd("X1")}, {2.2, cmd("S1")}});
  // streaming 0..0.5 s, then one frame each for R1, R2, R3, 10 for G10, then streaming again from 2.2 s
  int before = 0, q = 0, euler = 0, raw_full = 0, gather = 0, after = 0;
  double last_gather_ts = -1;
  for (const DataFields& d : c.data) {
    double t = (d.get(FieldId::ts) - 1e6) * 1e-6;
    if (d.has(FieldId::q1)) {
      ++q;
      double norm = std::sqrt(d.get(FieldId::q1) * d.get(FieldId::q1) + d.get(FieldId::q2) * d.get(FieldId::q2) +
                              d.get(FieldId::q3) * d.get(FieldId::q3) + d.get(FieldId::q4) * d.get(FieldId::q4));
      EXPECT_NEAR(norm, 1.0, 1e-5);
      EXPECT_NEAR(d.get(FieldId::q1), std::cos(cfg.flight.initial_yaw_rad / 2), 1e-5);  // on the ground
    } else if (d.has(FieldId::x_c)) {
      ++euler;
      EXPECT_NEAR(d.get(FieldId::z_c), std::lround(cfg.flight.initial_yaw_rad * 1000), 1);
      EXPECT_NEAR(d.get(FieldId::z), d.get(FieldId::z_c), 60);  // mag heading within a few degrees
      EXPECT_NEAR(d.get(FieldId::x), 0, 30);
    } else if (t < 0.51) {
      ++before;
    } else if (t > 0.99 && t < 1.01) {
      ++raw_full;
      EXPECT_TRUE(d.has(FieldId::mx) && d.has(FieldId::p) && d.has(FieldId::t));
    } else if (t > 1.59 && t < 1.75) {
      ++gather;
      if (last_gather_ts >= 0) {
        EXPECT_EQ(d.get(FieldId::ts) - last_gather_ts, 10000.0);  // 100 Hz
      }
      last_gather_ts = d.get(FieldId::ts);
    } else if (t >= 2.19) {
      ++after;
    } else {
      ADD_FAILURE() << "unexpected D frame at t=" << t;
    }
  }
  // a command takes effect at the first sample after the batch before it (0.01 s steps)
  EXPECT_NEAR(before, 0.49 * 400 + 1, 1);
  EXPECT_EQ(raw_full, 1);
  EXPECT_EQ(q, 1);
  EXPECT_EQ(euler, 1);
  EXPECT_EQ(gather, 10);
  EXPECT_NEAR(after, 0.81 * 400 + 1, 2);
  int errors = 0, logs = 0;
  for (const Frame& f : c.frames) {
    errors += f.code == 'E';
    logs += f.code == 'L';
  }
  EXPECT_EQ(errors, 1);  // the X1
  EXPECT_GE(logs, 4);    // start, stopped, gather, gather done, streaming
  EXPECT_EQ(board.counters().commands, 6u);
}

TEST(SimulatedBoard, WaitsOnTheGroundForS1) {
  SimulatedBoardConfig cfg;
  cfg.line.stream_on_start = false;
  SimulatedBoard board(cfg);
  std::vector<TruthSample> truth;
  board.setTruthCallback([&](const TruthSample& s) { truth.push_back(s); });
  Capture c = run(board, 30.0, 0.05, {{2.0, cmd("G50")}, {20.0, cmd("S1")}});
  // gather at rest, nothing else until S1; the flight starts only then
  // (a command takes effect at the first sample after the batch before it: 19.95 s)
  int gathered = 0;
  for (const DataFields& d : c.data) gathered += d.get(FieldId::ts) < 1e6 + 19.95e6;
  EXPECT_EQ(gathered, 50);
  for (const TruthSample& s : truth) {
    if (s.t_board_s < 19.95) {
      ASSERT_EQ(s.t_flight_s, 0.0) << s.t_board_s;
    }
    if (s.t_board_s < 27.9) {
      ASSERT_LT(s.state.velocity_enu_mps.norm(), 1e-9);  // 8 s still after S1
    }
  }
  EXPECT_GT(truth.back().state.velocity_enu_mps.norm(), 1.0);  // rolling by 30 s
  EXPECT_NEAR(c.data.size(), 50 + 10.05 * 400, 2);
}

TEST(SimulatedBoard, LoopStartsTheNextLapWhereTheLastLanded) {
  SimulatedBoardConfig cfg;
  cfg.loop = true;
  cfg.flight.duration_s = 100.0;
  cfg.imu_rate_hz = 50;
  cfg.gather_rate_hz = 50;
  std::unique_ptr<SimulatedBoard> made;
  try {
    made.reset(new SimulatedBoard(cfg));
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  SimulatedBoard& board = *made;
  std::vector<TruthSample> truth;
  board.setTruthCallback([&](const TruthSample& s) { truth.push_back(s); });
  OutputQueue q;
  board.runUntil(210.0, q);
  ASSERT_FALSE(board.finished());
  double max_jump = 0;
  for (size_t i = 1; i < truth.size(); ++i)
    max_jump = std::max(max_jump, (truth[i].state.position_enu_m - truth[i - 1].state.position_enu_m).norm());
  EXPECT_LT(max_jump, 20.0 / 50 + 1e-6);  // never faster than 20 m/s: no teleport
  EXPECT_EQ(truth.back().lap, 2);
  EXPECT_GT(truth.back().state.position_enu_m.head<2>().norm(), 1.0);
}

TEST(SimulatedBoard, TruthMatchesWhatTheSensorsSee) {
  SimulatedBoardConfig cfg;
  cfg.line.seed = 2;
  SimulatedBoard board(cfg);
  std::vector<TruthSample> truth;
  board.setTruthCallback([&](const TruthSample& s) { truth.push_back(s); });
  Capture c = run(board, 60.0, 0.05);
  const TruthCalibration& cal = board.truthCalibration();
  // calibrated raw accelerometer against the true specific force, along the flight
  size_t k = 0;
  double sum2 = 0;
  int n = 0;
  for (const DataFields& d : c.data) {
    while (k < truth.size() && truth[k].ts_us != static_cast<uint32_t>(d.get(FieldId::ts))) ++k;
    ASSERT_LT(k, truth.size());
    ASSERT_EQ(truth[k].n, d.get(FieldId::n));
    double az = cal.accel_gain.z() * (d.get(FieldId::az) - cal.accel_offset_counts.z()) * kAccelMps2PerCount;
    sum2 += (az - truth[k].sensors.accel_mps2.z()) * (az - truth[k].sensors.accel_mps2.z());
    ++n;
  }
  EXPECT_LT(std::sqrt(sum2 / n), 0.06);  // 4 mg noise + quantization
  EXPECT_GT(n, 20000);
}

TEST(OutputQueue, CountsFramesOnlyWhenWritten) {
  OutputQueue q(100);
  EXPECT_TRUE(q.appendFrame("$PCDx:1,*\r\n", 11, 'D'));
  q.appendRaw("zz", 2);
  EXPECT_TRUE(q.appendFrame("$PCG$GPX*00*\r\n", 14, 'G'));
  q.consume(10);
  EXPECT_EQ(q.counters().frames_sent, 0u);
  q.consume(1);
  EXPECT_EQ(q.counters().frames_sent, 1u);
  EXPECT_EQ(q.counters().data_frames_sent, 1u);
  q.consume(100);
  EXPECT_EQ(q.counters().frames_sent, 2u);
  EXPECT_EQ(q.counters().gps_frames_sent, 1u);
  std::string big(60, 'a');
  EXPECT_TRUE(q.appendFrame(big.data(), big.size(), 'D'));
  EXPECT_FALSE(q.appendFrame(big.data(), big.size(), 'D'));  // over 100 bytes
  EXPECT_EQ(q.counters().frames_overflowed, 1u);
  q.discard();
  EXPECT_EQ(q.counters().frames_discarded, 1u);
  EXPECT_TRUE(q.empty());
}

TEST(SimulatedBoard, StreamsItsEstimateWhenAsked) {
  SimulatedBoardConfig cfg;
  cfg.line.seed = 2;
  cfg.cooked_rate_hz = 10.0;
  SimulatedBoard board(cfg);
  std::vector<TruthSample> truth;
  board.setTruthCallback([&](const TruthSample& s) { truth.push_back(s); });
  Capture c = run(board, 30.0, 0.05);
  EXPECT_EQ(c.counters.frames_dropped, 0u);
  // One group per frame in turn, 10 a second: about 100 of each in 30 s.
  EXPECT_NEAR(countWith(c, FieldId::q1), 100, 2);
  EXPECT_NEAR(countWith(c, FieldId::latG), 100, 2);
  EXPECT_NEAR(countWith(c, FieldId::vx), 100, 2);
  EXPECT_EQ(countWith(c, FieldId::q1), countWith(c, FieldId::altP));
  EXPECT_EQ(countWith(c, FieldId::latG), countWith(c, FieldId::hdop));
  size_t k = 0;
  int checked = 0;
  for (const DataFields& d : c.data) {
    if (!d.has(FieldId::q1) && !d.has(FieldId::latG) && !d.has(FieldId::vx)) continue;
    EXPECT_TRUE(d.has(FieldId::ax));  // a streamed raw frame that carries them
    EXPECT_EQ(d.has(FieldId::q1) + d.has(FieldId::latG) + d.has(FieldId::vx), 1);
    while (k < truth.size() && truth[k].ts_us != static_cast<uint32_t>(d.get(FieldId::ts))) ++k;
    ASSERT_LT(k, truth.size());
    const TruthSample& t = truth[k];
    if (d.has(FieldId::q1)) {
      EXPECT_NEAR(d.get(FieldId::q1), t.state.q_body_to_enu.w(), 1e-6);
      EXPECT_NEAR(d.get(FieldId::q4), t.state.q_body_to_enu.z(), 1e-6);
      EXPECT_NEAR(d.get(FieldId::altP), t.alt_msl_m, 0.01);
    } else if (d.has(FieldId::latG)) {
      EXPECT_NEAR(d.get(FieldId::latG), t.lat_deg, 1e-7);
      EXPECT_NEAR(d.get(FieldId::lonG), t.lon_deg, 1e-7);
      EXPECT_NEAR(d.get(FieldId::hdop), t.hdop * 100.0, 0.5);
    } else {
      // The board's world is X north, Y east, Z up.
      EXPECT_NEAR(d.get(FieldId::vx), t.state.velocity_enu_mps.y(), 1e-3);
      EXPECT_NEAR(d.get(FieldId::vy), t.state.velocity_enu_mps.x(), 1e-3);
      EXPECT_NEAR(d.get(FieldId::px), t.state.position_enu_m.y(), 0.01);
      EXPECT_NEAR(d.get(FieldId::pz), t.state.position_enu_m.z(), 0.01);
    }
    ++checked;
  }
  EXPECT_GT(checked, 290);
}
