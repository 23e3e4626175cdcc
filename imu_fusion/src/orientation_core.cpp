// Explicit instantiations of the portable orientation filters: the MCU library
// (scripts/mcu_check.sh) builds the float ones, the host both. Compiling them here also
// catches template errors in code paths no test happens to call.
#include "imu_fusion/orientation/complementary.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/kalman_angle.h"
#include "imu_fusion/orientation/madgwick.h"
#include "imu_fusion/orientation/mahony.h"

namespace imu_fusion {
namespace orientation {

template class Mahony<float>;
template class Madgwick<float>;
template class Complementary<float>;
template class KalmanAngle<float>;
template class Decoupled<float>;
#ifndef IMU_FUSION_FLOAT_ONLY
template class Mahony<double>;
template class Madgwick<double>;
template class Complementary<double>;
template class KalmanAngle<double>;
template class Decoupled<double>;
#endif

}  // namespace orientation
}  // namespace imu_fusion
