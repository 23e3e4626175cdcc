// What the image computes, shared word for word by the firmware (float, Cortex-M4F) and
// the host reference (float, host compiler): the Mahony filter and the stack's default
// filter (Decoupled) over the embedded BROAD slice, the altitude blend (Kalman) over the
// embedded barometer/GPS sequence, and the results as board frames through the portable
// frame encoder. No heap, no exceptions, no printf: the same rules as the cores.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "baro_altitude/altitude_estimator.h"
#include "embedded_input.h"
#include "imu_board_driver/frame_encoder.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/mahony.h"

namespace mcu {

constexpr uint32_t kQuatReportEvery = 250;  // IMU samples between quaternion frames
constexpr uint32_t kAltReportEvery = 50;    // barometer/GPS events between altitude frames
constexpr uint32_t kMaxReports = 160;

struct QuatReport {
  uint32_t n;
  float w, x, y, z;
};
struct AltReport {
  uint32_t n;
  float altitude_m;
};

// Runs one orientation filter over the slice: the gyro/accelerometer step then (with_mag)
// the magnetometer reading, as the AHRS node feeds it. Records every kQuatReportEvery-th
// sample and the last one. Returns the number of reports.
template <class Filter>
uint32_t runOrientation(Filter& filter, bool with_mag, QuatReport* out) {
  const float dt_s = 1.0f / kImuRateHz;
  uint32_t count = 0;
  for (uint32_t i = 0; i < kImuSamples; ++i) {
    const float* s = kImu[i];
    filter.update(s, s + 3, dt_s);
    if (with_mag) filter.updateMag(s + 6);
    const uint32_t n = i + 1;
    if ((n % kQuatReportEvery == 0 || n == kImuSamples) && count < kMaxReports) {
      const auto q = filter.quaternion();
      out[count++] = QuatReport{n, q.w, q.x, q.y, q.z};
    }
  }
  return count;
}

inline baro_altitude::AltitudeEstimatorConfig<float> altitudeConfig() {
  baro_altitude::AltitudeEstimatorConfig<float> c;
  c.mode = baro_altitude::BlendMode::kKalman;
  c.reference.mode = baro_altitude::ReferenceMode::kGps;  // start altitude from the GPS
  c.reference.reference_altitude_m = 100.0f;               // provisional until then
  return c;
}

// The altitude blend over the barometer/GPS events; a report every kAltReportEvery
// events (once the solution is valid) and after the last one.
inline uint32_t runAltitude(baro_altitude::AltitudeEstimator<float>& est, AltReport* out) {
  uint32_t count = 0;
  for (uint32_t i = 0; i < kAltEventCount; ++i) {
    const AltEvent& e = kAltEvents[i];
    const int64_t t_us = static_cast<int64_t>(e.t_us);
    if (e.kind == AltEvent::kPressure) {
      est.addTemperature(t_us, e.b);
      est.addPressure(t_us, e.a);
    } else {
      est.addGps(t_us, e.a, e.b, e.c);
    }
    const uint32_t n = i + 1;
    if (n % kAltReportEvery == 0 || n == kAltEventCount) {
      const auto s = est.solution();
      if (s.valid && count < kMaxReports) out[count++] = AltReport{n, s.altitude_msl_m};
    }
  }
  return count;
}

// Frames: an L frame naming the series ("$PCLmahony*"), then one D frame per report.
// Orientation: n (sample count), q1..q4 (q1 the scalar part, 7 decimals); altitude: n
// (event count), altP (fused altitude above MSL, m, 4 decimals). CR LF and checksums.
template <class Sink>
bool emitLabel(Sink& sink, const char* label, size_t len) {
  char frame[300];
  if (imu_board::encodeFrame(frame, sizeof(frame), 'P', 'C', 'L', label, len, true, true) == 0) return false;
  sink(frame);
  return true;
}

template <class Sink>
bool emitQuats(Sink& sink, const char* label, size_t label_len, const QuatReport* r, uint32_t count) {
  bool ok = emitLabel(sink, label, label_len);
  char frame[300];
  imu_board::DataFrameWriter w;
  for (uint32_t i = 0; i < count; ++i) {
    w.clear();
    w.addInt("n", r[i].n);
    w.addFloat("q1", r[i].w, 7);
    w.addFloat("q2", r[i].x, 7);
    w.addFloat("q3", r[i].y, 7);
    w.addFloat("q4", r[i].z, 7);
    const size_t len = w.encode(frame, sizeof(frame), 'P', 'C', true, true);
    if (len == 0) { ok = false; continue; }
    sink(frame);
  }
  return ok;
}

template <class Sink>
bool emitAltitudes(Sink& sink, const AltReport* r, uint32_t count) {
  bool ok = emitLabel(sink, "altitude", 8);
  char frame[300];
  imu_board::DataFrameWriter w;
  for (uint32_t i = 0; i < count; ++i) {
    w.clear();
    w.addInt("n", r[i].n);
    w.addFloat("altP", r[i].altitude_m, 4);
    const size_t len = w.encode(frame, sizeof(frame), 'P', 'C', true, true);
    if (len == 0) { ok = false; continue; }
    sink(frame);
  }
  return ok;
}

// Emulator clock ticks spent in each part (0 on the host, which has no such clock).
struct RunTicks {
  uint64_t mahony = 0, decoupled = 0, altitude = 0;
  uint64_t mahony_6d = 0;  // Mahony without the magnetometer (the board's 400 Hz IMU step)
};

// The whole run: Mahony and Decoupled with the magnetometer, the altitude blend, and
// Mahony once more without the magnetometer. ticks() reads a free-running clock; returns false when a frame could
// not be encoded or a series is empty.
template <class Sink, class Ticks>
bool runAll(Sink& sink, Ticks ticks, RunTicks* spent) {
  static QuatReport mahony_reports[kMaxReports];
  static QuatReport decoupled_reports[kMaxReports];
  static QuatReport mahony_6d_reports[kMaxReports];
  static AltReport altitude_reports[kMaxReports];
  static imu_fusion::orientation::Mahony<float> mahony;
  static imu_fusion::orientation::Mahony<float> mahony_6d;
  static imu_fusion::orientation::Decoupled<float> decoupled;
  static baro_altitude::AltitudeEstimator<float> altitude(altitudeConfig());

  uint64_t t0 = ticks();
  const uint32_t nm = runOrientation(mahony, true, mahony_reports);
  uint64_t t1 = ticks();
  const uint32_t nd = runOrientation(decoupled, true, decoupled_reports);
  uint64_t t2 = ticks();
  const uint32_t na = runAltitude(altitude, altitude_reports);
  uint64_t t3 = ticks();
  const uint32_t n6 = runOrientation(mahony_6d, false, mahony_6d_reports);
  uint64_t t4 = ticks();
  spent->mahony_6d = t4 - t3;
  spent->mahony = t1 - t0;
  spent->decoupled = t2 - t1;
  spent->altitude = t3 - t2;

  bool ok = emitQuats(sink, "mahony", 6, mahony_reports, nm);
  ok = emitQuats(sink, "decoupled", 9, decoupled_reports, nd) && ok;
  ok = emitAltitudes(sink, altitude_reports, na) && ok;
  ok = emitQuats(sink, "mahony_6d", 9, mahony_6d_reports, n6) && ok;
  return ok && nm > 0 && nd > 0 && na > 0 && n6 > 0;
}

}  // namespace mcu
