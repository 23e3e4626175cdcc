// Rest detector of the portable orientation core: the sensor lies still while its gyro
// and accelerometer stay steady (each within a threshold of its low-pass), the low-passed
// gyro is small and |a| is near g, for at least rest_min_time_s. At rest the gyro reads
// its bias, which lets the filters learn it quickly.
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/orientation/low_pass.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct RestParams {
  // At rest the low-passed gyro stays below this and deviates from its low-pass by less
  // than it, rad/s (2 deg/s: above any MEMS bias worth learning at rest).
  S rest_gyro_threshold_rad_s = S(0.035);
  // Accelerometer deviation from its low-pass and from g allowed at rest, m/s^2.
  S rest_acc_threshold_mps2 = S(0.5);
  // Time the conditions must hold before the sensor counts as resting, s.
  S rest_min_time_s = S(1.5);
  // Low-pass time constant of the rest detector's signals, s.
  S rest_filter_tau_s = S(0.5);

  template <class V>
  void visit(V&& v) {
    v("rest_gyro_threshold_rad_s", rest_gyro_threshold_rad_s, "rest detection gyro threshold, rad/s");
    v("rest_acc_threshold_mps2", rest_acc_threshold_mps2, "rest detection accelerometer threshold, m/s^2");
    v("rest_min_time_s", rest_min_time_s, "conditions must hold this long to count as rest, s");
    v("rest_filter_tau_s", rest_filter_tau_s, "rest detector low-pass time constant, s");
  }
};

// The low-pass gain and the thresholds squared for one time step; | |a| - g | < ta is
// tested as (g - ta)^2 < |a|^2 < (g + ta)^2.
template <typename S>
struct RestCoefficients {
  S k = S(0), gyr2 = S(0), acc2 = S(0), norm_lo2 = S(0), norm_hi2 = S(0), min_time_s = S(0);
  void design(const RestParams<S>& p, S gravity, S dt_s) {
    k = lowPassGain(p.rest_filter_tau_s, dt_s);
    const S tg = p.rest_gyro_threshold_rad_s, ta = p.rest_acc_threshold_mps2;
    gyr2 = tg * tg;
    acc2 = ta * ta;
    const S lo = gravity - ta, hi = gravity + ta;
    norm_lo2 = lo > S(0) ? lo * lo : S(-1);
    norm_hi2 = hi > S(0) ? hi * hi : S(-1);
    min_time_s = p.rest_min_time_s;
  }
};

template <typename S>
class RestDetector {
 public:
  void reset() { initialised_ = false; rest_time_s_ = S(0); }
  // One sample with coefficients designed for (about) this dt; true while resting.
  bool update(const RestCoefficients<S>& c, const Vec3<S>& gyr, const Vec3<S>& acc, S dt) {
    if (!initialised_) {
      gyr_lp_ = gyr;
      acc_lp_ = acc;
      initialised_ = true;
    }
    // Low-pass both signals.
    gyr_lp_ += (gyr - gyr_lp_) * c.k;
    acc_lp_ += (acc - acc_lp_) * c.k;
    // Still: both steady, the gyro small, |a| near g.
    const S a2 = acc.squaredNorm();
    const bool still = (gyr - gyr_lp_).squaredNorm() < c.gyr2 && gyr_lp_.squaredNorm() < c.gyr2 &&
                       (acc - acc_lp_).squaredNorm() < c.acc2 && a2 > c.norm_lo2 && a2 < c.norm_hi2;
    // Rest once still for the minimum time.
    rest_time_s_ = still ? rest_time_s_ + dt : S(0);
    return rest_time_s_ >= c.min_time_s;
  }
  bool atRest(const RestParams<S>& p) const { return rest_time_s_ >= p.rest_min_time_s; }
  // The low-passed raw gyro (the bias at rest).
  const Vec3<S>& gyrLowPass() const { return gyr_lp_; }

 private:
  bool initialised_ = false;
  Vec3<S> gyr_lp_, acc_lp_;
  S rest_time_s_ = S(0);
};

}  // namespace orientation
}  // namespace imu_fusion
