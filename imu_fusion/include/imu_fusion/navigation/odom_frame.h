// REP 105 `odom` frame: continuous by construction. The filter's `map` pose may jump
// when GPS corrects it; the odom pose instead integrates the filter's velocity, and its
// yaw follows only the filter's predicted yaw increments, so measurement corrections
// never move it. map -> odom (a yaw and a translation) absorbs the difference.
#pragma once

#include "imu_fusion/navigation/nav_types.h"

namespace imu_fusion {
namespace navigation {

/// Yaw (about world z) of a world <- body rotation: heading of the body x axis.
double yawOf(const Quat& q);
/// Wrap an angle to (-pi, pi].
double wrapAngle(double a);

class OdomFrame {
 public:
  /// Start with odom == map at the given pose.
  void reset(const Vec3& map_position_m);

  /// Before a measurement update: remember the yaw; after it: fold the yaw change into
  /// the map->odom yaw (the update must not rotate odom).
  void noteYawBeforeUpdate(const Quat& q_map) { yaw_before_update_ = yawOf(q_map); }
  void noteYawAfterUpdate(const Quat& q_map) {
    yaw_map_minus_odom_ = wrapAngle(yaw_map_minus_odom_ + wrapAngle(yawOf(q_map) - yaw_before_update_));
  }
  /// After each prediction: integrate the velocity (map) into the odom position.
  void integrate(const Vec3& velocity_map_mps, double dt_s);

  Vec3 position() const { return p_odom_; }
  Quat orientation(const Quat& q_map_body) const;
  /// map <- odom: rotation about z by yawMapMinusOdom() and this translation.
  Quat mapFromOdomRotation() const;
  Vec3 mapFromOdomTranslation(const Vec3& map_position_m) const;
  double yawMapMinusOdom() const { return yaw_map_minus_odom_; }

 private:
  Vec3 p_odom_ = Vec3::Zero();
  double yaw_map_minus_odom_ = 0.0;
  double yaw_before_update_ = 0.0;
};

}  // namespace navigation
}  // namespace imu_fusion
