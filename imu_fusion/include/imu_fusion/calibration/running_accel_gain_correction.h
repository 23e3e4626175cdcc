// Running accelerometer gain correction (thesis 3.37): while the board is at rest the
// mean length of the (already calibrated) acceleration must equal gravity; the ratio
// gravity / mean|a| is a common scale factor for the three axes that absorbs slow gain
// drift (temperature, ageing) without a new calibration.
//
// Portable: header only, no heap, no exceptions, fixed-size state, Scalar = float on the
// MCU, double on the host. Usage in the driver or the fusion (switch it on by calling
// update(); a = factor() * a_calibrated):
//   RunningAccelGainCorrection<float> corr;            // default Config
//   if (corr.update(ax, ay, az, gx, gy, gz)) {}        // every sample; only rest counts
//   ax *= corr.factor(); ay *= corr.factor(); az *= corr.factor();
//
// A sample counts as "at rest" when the gyro rate is below max_gyro_radps (overload
// without gyro: the caller vouches for rest) and | |a| / gravity - 1 | is below
// rest_tolerance (this rejects motion; it also bounds the correction it can learn).
// The mean |a| is a plain average over the first window_samples accepted samples and
// then an exponential average with weight 1 / window_samples. factor() stays 1 until
// min_samples samples were accepted, and is clamped to 1 +- max_correction.
#pragma once

// C headers: the bare-metal toolchain ships newlib but no C++ standard library.
#include <math.h>
#include <stdint.h>

#include "imu_fusion/gravity.h"

namespace imu_fusion {
namespace calibration {
namespace running_gain_detail {
inline float squareRoot(float x) { return sqrtf(x); }
inline double squareRoot(double x) { return sqrt(x); }
inline float absolute(float x) { return fabsf(x); }
inline double absolute(double x) { return fabs(x); }
}  // namespace running_gain_detail

template <typename Scalar>
class RunningAccelGainCorrection {
 public:
  struct Config {
    Scalar gravity = Scalar(kStandardGravityMps2);     // m/s^2 (or the input's unit)
    Scalar rest_tolerance = Scalar(0.1);  // relative | |a| - g | accepted as rest
    Scalar max_gyro_radps = Scalar(0.05); // rest: |w| below this
    uint32_t min_samples = 200;      // before factor() leaves 1
    uint32_t window_samples = 2000;  // averaging length (samples)
    Scalar max_correction = Scalar(0.05); // factor limited to [1 - x, 1 + x]
  };

  RunningAccelGainCorrection() { reset(); }
  explicit RunningAccelGainCorrection(const Config& config) : config_(config) { reset(); }

  void configure(const Config& config) {
    config_ = config;
    reset();
  }
  const Config& config() const { return config_; }

  void reset() {
    mean_magnitude_ = config_.gravity;
    accepted_ = 0;
  }

  // An at-rest sample (the caller vouches for rest). Returns true when it was used.
  bool update(Scalar ax, Scalar ay, Scalar az) {
    const Scalar m = running_gain_detail::squareRoot(ax * ax + ay * ay + az * az);
    if (!(m == m) || !(config_.gravity > Scalar(0))) return false;  // NaN, bad config
    if (running_gain_detail::absolute(m / config_.gravity - Scalar(1)) > config_.rest_tolerance) return false;
    const uint32_t window = config_.window_samples > 0 ? config_.window_samples : 1;
    if (accepted_ < window) {
      ++accepted_;
      mean_magnitude_ += (m - mean_magnitude_) / Scalar(accepted_);
    } else {
      mean_magnitude_ += (m - mean_magnitude_) / Scalar(window);
    }
    return true;
  }

  // A sample of acceleration and gyro rate (rad/s): used only when the rate says rest.
  bool update(Scalar ax, Scalar ay, Scalar az, Scalar gx, Scalar gy, Scalar gz) {
    const Scalar w2 = gx * gx + gy * gy + gz * gz;
    if (!(w2 <= config_.max_gyro_radps * config_.max_gyro_radps)) return false;
    return update(ax, ay, az);
  }

  // Scale factor for all three axes: gravity / mean |a| (1 until converged()).
  Scalar factor() const {
    if (!converged() || !(mean_magnitude_ > Scalar(0))) return Scalar(1);
    Scalar f = config_.gravity / mean_magnitude_;
    const Scalar lo = Scalar(1) - config_.max_correction, hi = Scalar(1) + config_.max_correction;
    if (f < lo) f = lo;
    if (f > hi) f = hi;
    return f;
  }
  bool converged() const { return accepted_ >= config_.min_samples; }
  // Thesis 3.37's gain_correction = mean|a| / g (the inverse of factor(), unclamped).
  Scalar gainCorrection() const { return mean_magnitude_ / config_.gravity; }
  Scalar meanMagnitude() const { return mean_magnitude_; }
  uint32_t acceptedSamples() const { return accepted_; }

 private:
  Config config_;
  Scalar mean_magnitude_;
  uint32_t accepted_;
};

}  // namespace calibration
}  // namespace imu_fusion
