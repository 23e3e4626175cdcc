// The accelerometer preprocessor driven as the filters drive it: its coefficients
// designed for each step's dt (a filter redesigns them when dt or a parameter changes),
// then applied. For the preprocessor's own tests.
#pragma once

#include "imu_fusion/orientation/accel_preprocessor.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
class DrivenPreprocessor : public AccelPreprocessor<S> {
 public:
  DrivenPreprocessor() { this->reset(); }
  Vec3<S> apply(const AccelParams<S>& p, const Vec3<S>& gyr, const Vec3<S>& acc, const Vec3<S>& up_body, S dt,
                S* trust) {
    if (dt > S(0) && sm::isFinite(dt)) this->design(&c_, p, dt);
    return AccelPreprocessor<S>::apply(p, c_, gyr, acc, up_body, dt, trust);
  }

 private:
  AccelPreprocessorCoefficients<S> c_;
};

}  // namespace orientation
}  // namespace imu_fusion
