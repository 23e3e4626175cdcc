// The driver's host-side health pieces: wall-clock step detection, per-sensor silence,
// the board's status flags.
#include <gtest/gtest.h>

#include <cmath>

#include "imu_board_driver/host_clock.h"
#include "imu_board_driver/sensor_watch.h"

using namespace imu_board;

namespace {

// Readings every 10 ms for `seconds`, the wall clock stepping by step_s at `at_s`.
struct StepRun {
  WallClockStepDetector detector;
  double steady = 1000.0, wall = 1.7e9;
  std::vector<double> steps;
  void advance(double seconds, double step_s = 0, double at_s = -1, double slew_ppm = 0) {
    for (double t = 0; t < seconds; t += 0.01) {
      steady += 0.01;
      wall += 0.01 * (1.0 + slew_ppm * 1e-6);
      if (at_s >= 0 && std::fabs(t - at_s) < 0.005) wall += step_s;
      const double s = detector.update({wall, steady});
      if (s != 0) steps.push_back(s);
    }
  }
};

TEST(WallClockStep, StepsBothWaysBySecondsAndHoursAreSeen) {
  for (double step : {-3600.0, -5.0, -0.5, 0.5, 5.0, 3600.0, 86400.0}) {
    StepRun run;
    run.advance(10.0, step, 4.0);
    ASSERT_EQ(run.steps.size(), 1u) << step;
    EXPECT_NEAR(run.steps[0], step, 1e-6) << step;
    EXPECT_EQ(run.detector.steps(), 1u);
  }
}

TEST(WallClockStep, SlewAndSmallJitterAreNotSteps) {
  StepRun run;
  run.advance(60.0, 0, -1, 500.0);  // NTP's largest slew
  run.advance(10.0, 0.05, 3.0);     // below the 0.1 s threshold
  EXPECT_TRUE(run.steps.empty());
}

TEST(WallClockStep, RealClocksDoNotStepWhileReading) {
  WallClockStepDetector detector;
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(detector.update(readClocks()), 0.0);
  const ClockReading r = readClocks();
  EXPECT_GT(r.wall_s, 1.0e9);
  EXPECT_GT(r.steady_s, 0.0);
}

TEST(SensorWatch, WarnThenErrorThenOkAgain) {
  SensorWatch w(0.5, 4.0);
  EXPECT_EQ(w.health(0.0), SensorHealth::kNotSeen);
  w.seen(10.0);
  EXPECT_EQ(w.health(10.4), SensorHealth::kOk);
  EXPECT_EQ(w.health(10.6), SensorHealth::kWarn);
  EXPECT_EQ(w.health(14.1), SensorHealth::kError);
  EXPECT_NEAR(w.silentS(14.1), 4.1, 1e-9);
  w.seen(15.0);
  EXPECT_EQ(w.health(15.1), SensorHealth::kOk);
  w.restart(20.0);  // reconnect: silence counts again from here
  EXPECT_EQ(w.health(20.2), SensorHealth::kOk);
}

TEST(BoardStatus, ParsesTheThesisFlags) {
  BoardStatus st;
  EXPECT_FALSE(st.known());
  ASSERT_TRUE(st.parsePayload("ts:1000,n:4,ax:1,st:5555B0,"));
  EXPECT_TRUE(st.known());
  EXPECT_FALSE(st.failed(BoardElement::kAccelerometer));
  EXPECT_TRUE(st.failed(BoardElement::kGps));
  EXPECT_STREQ(BoardStatus::describe(st.code[static_cast<int>(BoardElement::kGps)]), "not found");
  EXPECT_STREQ(BoardStatus::describe(st.code[static_cast<int>(BoardElement::kSdCard)]), "not initialised");
  ASSERT_TRUE(st.parsePayload("st:A55555"));
  EXPECT_TRUE(st.failed(BoardElement::kAccelerometer));
  EXPECT_FALSE(st.failed(BoardElement::kGps));
}

TEST(BoardStatus, GarbageLeavesTheLastStatus) {
  BoardStatus st;
  ASSERT_TRUE(st.parsePayload("st:555555"));
  for (const char* bad : {"st:5555", "st:5555555", "st:55C555", "st:", "x:1,y:2", "st:55 555"})
    EXPECT_FALSE(st.parsePayload(bad)) << bad;
  EXPECT_EQ(st.code[0], '5');
  EXPECT_FALSE(st.failed(BoardElement::kBarometer));
}

}  // namespace
