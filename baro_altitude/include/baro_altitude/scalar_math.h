// Scalar math for the portable altitude core: float on the MCU, double on the host.
//
// The Cortex-M4F toolchain ships newlib without libstdc++, so <cmath> is not
// available there; these overloads dispatch to the C library's single- or
// double-precision functions (sqrtf/powf use the FPU's VSQRT and soft pow).
#ifndef BARO_ALTITUDE_SCALAR_MATH_H
#define BARO_ALTITUDE_SCALAR_MATH_H

#include <math.h>

namespace baro_altitude {

inline float scalarSqrt(float x) { return sqrtf(x); }
inline double scalarSqrt(double x) { return sqrt(x); }
inline float scalarPow(float x, float y) { return powf(x, y); }
inline double scalarPow(double x, double y) { return pow(x, y); }
inline float scalarExp(float x) { return expf(x); }
inline double scalarExp(double x) { return exp(x); }
inline float scalarAbs(float x) { return fabsf(x); }
inline double scalarAbs(double x) { return fabs(x); }

// True for a finite number; false for NaN and +-inf (inf - inf is NaN, and a
// NaN compares unequal to everything). No <cmath> and no compiler builtin needed.
template <typename Scalar>
inline bool isFinite(Scalar x) {
  const Scalar d = x - x;
  return d == d;
}

template <typename Scalar>
inline Scalar clampMin(Scalar x, Scalar lo) { return x < lo ? lo : x; }

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_SCALAR_MATH_H
