// Low-pass filters of the portable orientation core: the first-order gain and the
// second-order (Butterworth) low-pass of a 3-vector, with their coefficients designed
// once per time step (a filter redesigns them when dt moves by more than 1 %).
//
// Portable: no heap, no exceptions, fixed-size state, Scalar float or double.
#pragma once

#include "imu_fusion/orientation/quaternion.h"
#include "imu_fusion/orientation/scalar_math.h"

namespace imu_fusion {
namespace orientation {

// 1 - exp(-dt/tau): the gain of a first-order low-pass with time constant tau for a
// step dt; tau <= 0 means "no filtering" (gain 1).
template <typename S>
S lowPassGain(S tau_s, S dt_s) {
  if (!(tau_s > S(0))) return S(1);
  if (!(dt_s > S(0))) return S(0);
  return S(1) - sm::exp(-dt_s / tau_s);
}

// True when dt_s is within 1 % of the step the coefficients were designed for (sample
// jitter); false for the "never designed" marker dt = -1 and for NaN.
template <typename S>
bool sameStep(S dt_s, S designed_dt_s) {
  return sm::fabs(dt_s - designed_dt_s) <= S(0.01) * designed_dt_s;
}

// Second-order low-pass of a 3-vector with damping zeta (Butterworth: 1/sqrt(2)),
// written as a state-variable filter: y'' = wc^2 (x - y) - 2 zeta wc y', integrated
// semi-implicitly. The state is the output and its rate, so a float implementation
// keeps its precision even for cutoffs far below the sample rate (a direct-form biquad
// in float does not: its b0 ~ (wc dt)^2 vanishes against 1). The cutoff comes from a
// time constant, wc = sqrt(2) / tau, so it settles about as fast as a first-order
// low-pass of time constant tau but attenuates fast motion 40 dB per decade instead of 20.
template <typename S>
struct LowPass2Coefficients {
  S wc2_dt = S(0), damp_dt = S(0), dt = S(0);
  bool pass_through = true;
  void design(S tau_s, S dt_s, S zeta = S(0.70710678118654752440)) {
    pass_through = !(tau_s > S(0)) || !(dt_s > S(0));
    if (pass_through) return;
    S wc = S(1.41421356237) / tau_s;
    if (wc * dt_s > S(0.5)) wc = S(0.5) / dt_s;  // keep the integration stable
    wc2_dt = wc * wc * dt_s;
    damp_dt = S(2) * zeta * wc * dt_s;
    dt = dt_s;
  }
};

template <typename S>
struct LowPass2Vec3 {
  Vec3<S> y, v;
  void init(const Vec3<S>& x) { y = x; v = Vec3<S>(); }
  const Vec3<S>& step(const LowPass2Coefficients<S>& c, const Vec3<S>& x) {
    if (c.pass_through) { y = x; v = Vec3<S>(); return y; }
    v += (x - y) * c.wc2_dt - v * c.damp_dt;
    y += v * c.dt;
    return y;
  }
  bool isFinite() const { return y.isFinite() && v.isFinite(); }
};

}  // namespace orientation
}  // namespace imu_fusion
