#include "imu_fusion/navigation/odom_frame.h"

#include <cmath>

namespace imu_fusion {
namespace navigation {

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double yawOf(const Quat& q) {
  const Vec3 x_world = q * Vec3::UnitX();
  return std::atan2(x_world.y(), x_world.x());
}

void OdomFrame::reset(const Vec3& map_position_m) {
  p_odom_ = map_position_m;
  yaw_map_minus_odom_ = 0.0;
  yaw_before_update_ = 0.0;
}

void OdomFrame::integrate(const Vec3& v_map, double dt) {
  p_odom_ += mapFromOdomRotation().conjugate() * v_map * dt;
}

Quat OdomFrame::mapFromOdomRotation() const {
  return Quat(Eigen::AngleAxisd(yaw_map_minus_odom_, Vec3::UnitZ()));
}

Quat OdomFrame::orientation(const Quat& q_map_body) const {
  return (mapFromOdomRotation().conjugate() * q_map_body).normalized();
}

Vec3 OdomFrame::mapFromOdomTranslation(const Vec3& p_map) const {
  // p_map = R_mo * p_odom + t_mo
  return p_map - mapFromOdomRotation() * p_odom_;
}

}  // namespace navigation
}  // namespace imu_fusion
