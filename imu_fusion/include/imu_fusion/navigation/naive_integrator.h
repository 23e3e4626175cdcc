// The thesis's baseline (6.2): world-frame acceleration minus gravity integrated twice,
// with no aiding and no bias estimate. It diverges within seconds; it is computed next
// to the filter only so that the difference can be shown.
#pragma once

#include "imu_fusion/navigation/nav_types.h"

namespace imu_fusion {
namespace navigation {

class NaiveIntegrator {
 public:
  void reset(const Vec3& position_m, const Vec3& velocity_mps) {
    p_ = position_m;
    v_ = velocity_mps;
    started_ = true;
  }
  void clear() { started_ = false; }
  bool started() const { return started_; }

  /// `orientation` world <- body from the best attitude available (the thesis used its
  /// AHRS); `specific_force_body` raw (no bias removed).
  void step(const Quat& orientation, const Vec3& specific_force_body_mps2, double gravity_mps2, double dt_s) {
    if (!started_) return;
    const Vec3 a = orientation * specific_force_body_mps2 - Vec3(0.0, 0.0, gravity_mps2);
    p_ += v_ * dt_s + 0.5 * a * dt_s * dt_s;
    v_ += a * dt_s;
    q_ = orientation;
  }

  const Vec3& position() const { return p_; }
  const Vec3& velocity() const { return v_; }
  const Quat& orientation() const { return q_; }

 private:
  Vec3 p_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Quat q_ = Quat::Identity();
  bool started_ = false;
};

}  // namespace navigation
}  // namespace imu_fusion
