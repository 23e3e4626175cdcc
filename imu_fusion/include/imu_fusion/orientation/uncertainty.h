// A small, state-driven model of the orientation uncertainty of the complementary-type
// filters (Mahony, Madgwick, the default filter), for the covariance of imu/data:
// tilt is as good as the accelerometer's recent trust allows; heading is as good as the
// time since the last accepted magnetometer correction allows (gyro drift grows it).
#pragma once

#include "imu_fusion/orientation/scalar_math.h"

#include "imu_fusion/orientation/quaternion.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct UncertaintyParams {
  // Tilt standard deviation while the accelerometer is fully trusted, rad (0.5 deg).
  S tilt_std_rad = S(0.0087);
  // Heading standard deviation right after an accepted magnetometer correction, rad.
  S heading_std_rad = S(0.035);
  // Growth of the heading (and untrusted tilt) standard deviation by gyro drift, rad/s.
  S drift_std_rate_rad_s = S(0.0017);

  template <class V>
  void visit(V&& v) {
    v("tilt_std_rad", tilt_std_rad, "reported tilt standard deviation with a trusted accelerometer, rad");
    v("heading_std_rad", heading_std_rad, "reported heading standard deviation right after a mag correction, rad");
    v("drift_std_rate_rad_s", drift_std_rate_rad_s, "growth of the reported std without aiding, rad/s");
  }
};

template <typename S>
class UncertaintyTracker {
 public:
  void reset() { acc_age_s_ = S(0); mag_age_s_ = S(-1); }
  // Call once per gyro step with the accelerometer weight that was used (0..1).
  void step(S dt, S acc_weight) {
    advance(dt);
    accWeight(dt, acc_weight);
  }
  // step() in two halves, for a filter that handles the magnetometer before it knows
  // the accelerometer weight: advance() ages the heading (call it before magAccepted()
  // of the same step), accWeight() the tilt.
  void advance(S dt) {
    if (mag_age_s_ >= S(0)) mag_age_s_ += dt;
  }
  void accWeight(S dt, S acc_weight) {
    if (acc_weight > S(0.5)) acc_age_s_ = S(0); else acc_age_s_ += dt;
  }
  void magAccepted() { mag_age_s_ = S(0); }
  S tiltStd(const UncertaintyParams<S>& p) const {
    return clampValue(p.tilt_std_rad + p.drift_std_rate_rad_s * acc_age_s_, S(0), pi<S>());
  }
  // Never aided by a magnetometer: the heading is unknown (pi).
  S headingStd(const UncertaintyParams<S>& p) const {
    if (mag_age_s_ < S(0)) return pi<S>();
    return clampValue(p.heading_std_rad + p.drift_std_rate_rad_s * mag_age_s_, S(0), pi<S>());
  }

 private:
  S acc_age_s_ = S(0);
  S mag_age_s_ = S(-1);
};

}  // namespace orientation
}  // namespace imu_fusion
