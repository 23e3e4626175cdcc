// Scalar math of the portable orientation core: float overloads call the C library's
// single-precision functions (sinf, sqrtf -> VSQRT on the Cortex-M4F), double ones the
// double functions. The MCU toolchain ships newlib without libstdc++, so <cmath> and
// std:: overloads are not available there; without these overloads a float argument
// would silently be promoted to (software) double.
#pragma once

#include <math.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// The small vector/quaternion operations of the per-sample path are always inlined: left
// to its heuristics the compiler keeps some of them out of line (a call per quaternion
// product), and which ones changes with unrelated edits.
#if defined(__GNUC__)
#define IMU_FUSION_HOT_INLINE inline __attribute__((always_inline))
#else
#define IMU_FUSION_HOT_INLINE inline
#endif
namespace imu_fusion {
namespace orientation {
namespace sm {

#if defined(__SSE2__)
// The SSE square-root instruction itself (IEEE-exact, NaN for a negative argument like
// the library): the C library's sqrt must also set errno for a negative argument, so
// without -fno-math-errno every inlined sqrt carries a compare, a branch and a cold call.
inline float sqrt(float x) { return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x))); }
inline double sqrt(double x) { const __m128d v = _mm_set_sd(x); return _mm_cvtsd_f64(_mm_sqrt_sd(v, v)); }
#else
inline float sqrt(float x) { return sqrtf(x); }
inline double sqrt(double x) { return ::sqrt(x); }
#endif
inline float sin(float x) { return sinf(x); }
inline double sin(double x) { return ::sin(x); }
inline float cos(float x) { return cosf(x); }
inline double cos(double x) { return ::cos(x); }
inline float tan(float x) { return tanf(x); }
inline double tan(double x) { return ::tan(x); }
inline float asin(float x) { return asinf(x); }
inline double asin(double x) { return ::asin(x); }
inline float acos(float x) { return acosf(x); }
inline double acos(double x) { return ::acos(x); }
inline float atan2(float y, float x) { return atan2f(y, x); }
inline double atan2(double y, double x) { return ::atan2(y, x); }
inline float exp(float x) { return expf(x); }
inline double exp(double x) { return ::exp(x); }
inline float fmod(float x, float y) { return fmodf(x, y); }
inline double fmod(double x, double y) { return ::fmod(x, y); }
inline float fabs(float x) { return fabsf(x); }
inline double fabs(double x) { return ::fabs(x); }
// The largest finite value (no <limits> on the MCU toolchain).
template <typename S> S largest();
template <> inline float largest<float>() { return __FLT_MAX__; }
template <> inline double largest<double>() { return __DBL_MAX__; }
// A compiler builtin: no libm call, correct for NaN and +-inf.
inline bool isFinite(float x) { return __builtin_isfinite(x); }
inline bool isFinite(double x) { return __builtin_isfinite(x); }

}  // namespace sm
}  // namespace orientation
}  // namespace imu_fusion
