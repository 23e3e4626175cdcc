// Input gate of the portable orientation filters: the time step and the readings an
// update accepts. Every filter opens its update with acceptStepAndGyro() and tests its
// accelerometer and magnetometer with the same limits, so that all of them reject
// exactly the same inputs (NaN, Inf, zero-length vectors, a non-positive time step) and
// clamp a long step the same way.
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/orientation/low_pass.h"
#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

template <typename S>
struct GateParams {
  // Readings beyond these are treated as invalid (a corrupted sample, not motion):
  // gyro rad/s (100 rad/s = 5700 deg/s), accelerometer m/s^2 (100 g).
  S max_gyro_rad_s = S(100);
  S max_acc_mps2 = S(1000);
  // The time-step policy of the whole orientation path (classifyStep below): a step
  // longer than max_dt_s is a gap (an update clamps it to max_dt_s; the AHRS node
  // re-aligns instead), a stamp time_jump_back_s or more behind the last one is a new
  // time line (reset), a smaller step back is a sample out of order (skipped), s.
  S max_dt_s = S(0.5);
  S time_jump_back_s = S(1.0);

  template <class V>
  void visit(V&& v) {
    v("max_gyro_rad_s", max_gyro_rad_s, "gyro readings above this are invalid, rad/s");
    v("max_acc_mps2", max_acc_mps2, "accelerometer readings above this are invalid, m/s^2");
    v("max_dt_s", max_dt_s, "largest integrated time step, s");
    v("time_jump_back_s", time_jump_back_s, "a stamp this far behind the last one resets, s");
  }
};

// The limits squared once per parameter set, each clamped to the largest finite value,
// so that one comparison of a squared norm rejects too large, infinite and NaN readings.
template <typename S>
struct InputLimits {
  S gyr2 = S(0), acc2 = S(0);
  static S finiteSquare(S v) {
    const S v2 = v * v;
    return v2 > sm::largest<S>() ? sm::largest<S>() : v2;
  }
  void design(const GateParams<S>& p) {
    gyr2 = finiteSquare(p.max_gyro_rad_s);
    acc2 = finiteSquare(p.max_acc_mps2);
  }
  bool gyroOk(S g2) const { return g2 <= gyr2; }
  bool accOk(S a2) const { return a2 > S(1e-6) && a2 <= acc2; }
};

// Magnetometer: finite, non-zero, and not so large that squaring overflows float.
template <typename S>
bool validMag(const S* m) {
  if (m == nullptr) return false;
  const S n2 = Vec3<S>::fromArray(m).squaredNorm();
  return n2 > S(0) && n2 < S(1e30);
}

// The gate each filter's update opens with. Returns false when the update must be
// skipped (dt not positive or not finite, gyro invalid); otherwise *dt is clamped to
// max_dt_s, *g2 = |g|^2 and *new_step says whether dt is more than 1 % (sample jitter)
// from designed_dt_s, the step the filter's coefficients were designed for.
template <typename S>
bool acceptStepAndGyro(S* dt, S max_dt_s, S designed_dt_s, const InputLimits<S>& lim, const Vec3<S>& g, S* g2,
                       bool* new_step) {
  S d = *dt;
  if (!(d > S(0)) || !sm::isFinite(d)) return false;
  if (d > max_dt_s) d = max_dt_s;
  const S n2 = g.squaredNorm();
  if (!lim.gyroOk(n2)) return false;
  *dt = d;
  *g2 = n2;
  *new_step = !sameStep(d, designed_dt_s);
  return true;
}

// What a stream of stamped samples does with the step from the last sample's stamp.
enum class StepAction : unsigned char {
  kIntegrate,      // 0 < step <= max_dt_s
  kSkip,           // a repeated or slightly older stamp: its time is already integrated
  kResetJumpBack,  // time_jump_back_s or more back: a new time line (bag loop, /clock reset)
  kResetGap,       // longer than max_dt_s: the motion in between is unknown
};

template <typename S>
StepAction classifyStep(S step_s, const GateParams<S>& p) {
  if (step_s <= S(0)) return -step_s >= p.time_jump_back_s ? StepAction::kResetJumpBack : StepAction::kSkip;
  return step_s > p.max_dt_s ? StepAction::kResetGap : StepAction::kIntegrate;
}

}  // namespace orientation
}  // namespace imu_fusion
