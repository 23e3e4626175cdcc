// Accuracy of the filters on the real BROAD trials (optical ground truth), scored as the
// dataset does (mean over the trials of the RMSE over movement samples). The limits are
// the measured figures plus a small margin, so a regression fails; they are below the
// issue's targets where those were reached (see README "Orientation").
// The HDF5 trials are converted by scripts/broad_to_flat into the test's temp dir
// (C++ has no HDF5 reader here); without the data or python3-h5py the test skips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "imu_fusion/orientation/broad_trial.h"
#include "imu_fusion/orientation/decoupled.h"

using namespace imu_fusion::orientation;

namespace {

std::string dataDir() {
  const char* env = std::getenv("IMU_STACK_DATA_DIR");
  return env != nullptr ? env : IMU_STACK_DATA_DIR;
}

const char* kTrials[] = {"01_undisturbed_slow_rotation_A", "06_undisturbed_fast_rotation_A",
                         "10_undisturbed_slow_translation_A", "15_undisturbed_fast_translation_A",
                         "21_undisturbed_fast_combined", "24_disturbed_tapping_A",
                         "28_disturbed_stationary_magnet_A", "32_disturbed_attached_magnet_1cm"};

class BroadAccuracy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    trials_ = new std::vector<BroadTrial>();
    const std::string tmp = std::string(BROAD_TEST_TMP_DIR);
    std::system(("mkdir -p '" + tmp + "'").c_str());
    for (const char* name : kTrials) {
      const std::string h5 = dataDir() + "/broad/" + name + ".hdf5";
      if (std::FILE* f = std::fopen(h5.c_str(), "rb")) std::fclose(f);
      else { skip_reason_ = "BROAD trial missing: " + h5; return; }
      const std::string flat = tmp + "/" + name + ".bin";
      const std::string cmd = "/usr/bin/python3 '" BROAD_TO_FLAT "' '" + h5 + "' '" + flat + "'";
      if (std::system(cmd.c_str()) != 0) { skip_reason_ = "conversion failed (python3-h5py?): " + cmd; return; }
      BroadTrial t;
      std::string err;
      if (!loadBroadFlat(flat, &t, &err)) { skip_reason_ = err; return; }
      t.name = name;
      trials_->push_back(std::move(t));
    }
  }
  static void TearDownTestSuite() { delete trials_; trials_ = nullptr; }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
  }
  static BroadScore mean(const std::string& filter, bool use_mag) {
    auto f = makeOrientationFilter(filter);
    BroadScore m;
    for (const auto& t : *trials_) {
      const BroadScore s = scoreBroad(runBroadTrial(*f, t, use_mag), t);
      std::printf("  %-14s %s %-36s total %6.3f heading %6.3f inclination %6.3f\n", filter.c_str(),
                  use_mag ? "9D" : "6D", t.name.c_str(), s.total_rmse_deg, s.heading_rmse_deg,
                  s.inclination_rmse_deg);
      m.total_rmse_deg += s.total_rmse_deg / trials_->size();
      m.heading_rmse_deg += s.heading_rmse_deg / trials_->size();
      m.inclination_rmse_deg += s.inclination_rmse_deg / trials_->size();
    }
    std::printf("  %-14s %s mean total %.3f heading %.3f inclination %.3f\n", filter.c_str(), use_mag ? "9D" : "6D",
                m.total_rmse_deg, m.heading_rmse_deg, m.inclination_rmse_deg);
    return m;
  }
  static std::vector<BroadTrial>* trials_;
  static std::string skip_reason_;
};
std::vector<BroadTrial>* BroadAccuracy::trials_ = nullptr;
std::string BroadAccuracy::skip_reason_;

// Measured 2.27 / 0.722 deg (targets 3.3 / 0.75; VQF: 3.43 / 0.78 on the same trials;
// 2.32 / 0.785 with the readings rotated by the orientation at the end of the gyro
// step instead of its middle, decoupled.h "Sample instant").
TEST_F(BroadAccuracy, DefaultFilter9D) {
  const BroadScore m = mean("decoupled", true);
  EXPECT_LT(m.total_rmse_deg, 2.40);
  EXPECT_LT(m.inclination_rmse_deg, 0.75);
}

// Measured inclination 0.722 deg (target 0.75).
TEST_F(BroadAccuracy, DefaultFilter6D) {
  const BroadScore m = mean("decoupled", false);
  EXPECT_LT(m.inclination_rmse_deg, 0.75);
}

// Measured 4.12 deg (target 5.0).
TEST_F(BroadAccuracy, Mahony9D) {
  const BroadScore m = mean("mahony", true);
  EXPECT_LT(m.total_rmse_deg, 4.3);
}

// Madgwick at imu_tools' default gain: measured 6.09 / 3.15 (imu_tools: 6.53 / 3.15).
TEST_F(BroadAccuracy, Madgwick9D) {
  const BroadScore m = mean("madgwick", true);
  EXPECT_LT(m.total_rmse_deg, 6.4);
}

// Tilt hold (decoupled.h), synthetic and without data (measured: 0.10 deg with the hold,
// 0.78 without; 0.01 deg right after the tilt): a board lying upside down and
// slightly tilted (roll 179.5, pitch 1 deg, as phidgets_imu_upside_down.bag) is turned
// back and forth about the vertical at 0.45 rad/s by a gyro with 2 % cross-axis error
// (x and y see 2 and -1.5 % of the z rate). Integrated, that error cones gravity in the
// inertial frame; the hold recognises that the board does not tilt and keeps it out.
// Then a real tilt (11.5 deg at 0.2 rad/s) must pass at once.
namespace tilt_hold {

struct Run {
  double max_err_turning_deg = 0;  // estimated vs true vertical, turning phase after 3 s
  double err_after_tilt_deg = 0;   // right after the real tilt
};

Run run(bool hold) {
  Decoupled<double>::Params p;
  if (!hold) p.tilt_hold_rate_rad_s = 0;
  Decoupled<double> f(p);
  const double dt = 1.0 / 250;
  constexpr double kPi = 3.14159265358979;
  Quat<double> q = Quat<double>::fromAxisAngle(Vec3<double>(1, 0, 0), 179.5 * kPi / 180) *
                   Quat<double>::fromAxisAngle(Vec3<double>(0, 1, 0), 1.0 * kPi / 180);
  unsigned lcg = 12345;
  auto noise = [&lcg]() { lcg = lcg * 1664525u + 1013904223u; return ((lcg >> 8) / 16777216.0 - 0.5) * 0.2; };
  auto err = [&f, &q, kPi]() {
    const Vec3<double> up_est = f.quaternion().rotateInverse(Vec3<double>(0, 0, 1));
    const Vec3<double> up_true = q.rotateInverse(Vec3<double>(0, 0, 1));
    return std::acos(std::min(1.0, up_est.dot(up_true))) * 180 / kPi;
  };
  Run r;
  const int n_turn = 60 * 250, n_tilt = 250, n_after = 25;
  for (int i = 0; i < n_turn + n_tilt + n_after; ++i) {
    Vec3<double> w_earth;  // rotation rate in the earth frame
    if (i < n_turn) {
      const int period = i / 1000, phase = i % 1000;  // 4 s: 1 s turning, 3 s still
      if (phase < 250) w_earth = Vec3<double>(0, 0, period % 3 == 2 ? -0.45 : 0.45);
    } else if (i < n_turn + n_tilt) {
      w_earth = Vec3<double>(0.2, 0, 0);
    }
    const Vec3<double> w = q.rotateInverse(w_earth);
    q = (Quat<double>::fromRotationVector(w_earth * dt) * q).normalized();
    const double gyr[3] = {w.x + 0.02 * w.z, w.y - 0.015 * w.z, w.z};
    const Vec3<double> a = q.rotateInverse(Vec3<double>(0, 0, 9.81));
    const double acc[3] = {a.x + noise(), a.y + noise(), a.z + noise()};
    f.update(gyr, acc, dt);
    if (i > 3 * 250 && i < n_turn) r.max_err_turning_deg = std::max(r.max_err_turning_deg, err());
    if (i == n_turn + n_tilt) r.err_after_tilt_deg = err();
  }
  std::printf("  tilt hold %s: turning max error %.3f deg, right after an 11.5 deg tilt %.3f deg\n",
              hold ? "on " : "off", r.max_err_turning_deg, r.err_after_tilt_deg);
  return r;
}

}  // namespace tilt_hold

TEST(TiltHold, TurningAboutTheVerticalDoesNotConeTheTilt) {
  const tilt_hold::Run on = tilt_hold::run(true), off = tilt_hold::run(false);
  EXPECT_GT(off.max_err_turning_deg, 0.5);  // the effect is real without the hold
  EXPECT_LT(on.max_err_turning_deg, 0.25);
  EXPECT_LT(on.err_after_tilt_deg, 0.1);    // a real tilt is not held back
  EXPECT_LT(on.err_after_tilt_deg, off.err_after_tilt_deg + 0.05);
}

}  // namespace
