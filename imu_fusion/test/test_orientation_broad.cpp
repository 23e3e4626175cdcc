// Accuracy of the filters on the real BROAD trials (optical ground truth), scored as the
// dataset does (mean over the trials of the RMSE over movement samples). The limits are
// the measured figures plus a small margin, so a regression fails; they are below the
// issue's targets where those were reached (see README "Orientation").
// The HDF5 trials are converted by scripts/broad_to_flat into the test's temp dir
// (C++ has no HDF5 reader here); without the data or python3-h5py the test skips.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "imu_fusion/orientation/broad_trial.h"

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

// Measured 2.32 / 0.785 deg (targets 3.3 / 0.75: the inclination target is missed by
// 0.035 deg; VQF: 3.43 / 0.78 on the same trials).
TEST_F(BroadAccuracy, DefaultFilter9D) {
  const BroadScore m = mean("decoupled", true);
  EXPECT_LT(m.total_rmse_deg, 2.45);
  EXPECT_LT(m.inclination_rmse_deg, 0.80);
}

// Measured inclination 0.785 deg (target 0.75).
TEST_F(BroadAccuracy, DefaultFilter6D) {
  const BroadScore m = mean("decoupled", false);
  EXPECT_LT(m.inclination_rmse_deg, 0.80);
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

}  // namespace
