// Rise time, overshoot and settling time of a sampled step response.
#include "imu_fusion/calibration/step_response.h"

#include <algorithm>
#include <cmath>

namespace imu_fusion {
namespace calibration {
namespace {
// Time where the (direction-normalised) response first reaches level, interpolated; NaN if never.
double firstCrossing(const std::vector<double>& t, const std::vector<double>& u, double level) {
  if (!u.empty() && u[0] >= level) return t[0];
  for (std::size_t i = 1; i < u.size(); ++i) {
    if (u[i] >= level) {
      const double f = (level - u[i - 1]) / (u[i] - u[i - 1]);
      return t[i - 1] + f * (t[i] - t[i - 1]);
    }
  }
  return NAN;
}
}  // namespace

StepMetrics computeStepMetrics(const std::vector<double>& t, const std::vector<double>& y,
                               const StepMetricsOptions& o) {
  StepMetrics m;
  if (t.size() != y.size() || t.size() < 3) {
    m.error = "need at least 3 samples with matching time and value";
    return m;
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(y[i]) || (i > 0 && !(t[i] > t[i - 1]))) {
      m.error = "time must increase and values be finite (row " + std::to_string(i) + ")";
      return m;
    }
  }
  const double t0 = t.front(), duration = t.back() - t0;
  m.initial = std::isnan(o.initial_value) ? y.front() : o.initial_value;
  if (std::isnan(o.final_value)) {
    const double from = t.back() - o.final_window_fraction * duration;
    double s = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= from) s += y[i], ++n;
    m.final = s / static_cast<double>(n);
  } else {
    m.final = o.final_value;
  }
  m.amplitude = m.final - m.initial;
  if (!(std::fabs(m.amplitude) > o.min_amplitude)) {
    m.error = "no step: final and initial values are equal";
    return m;
  }
  // u: response as a fraction of the step, rising from 0 to 1.
  std::vector<double> u(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) u[i] = (y[i] - m.initial) / m.amplitude;
  const double t_lo = firstCrossing(t, u, o.rise_low), t_hi = firstCrossing(t, u, o.rise_high);
  if (std::isnan(t_lo) || std::isnan(t_hi)) {
    m.error = "the response never reaches the rise thresholds";
    return m;
  }
  m.rise_time_s = t_hi - t_lo;
  const std::size_t ipeak = static_cast<std::size_t>(std::max_element(u.begin(), u.end()) - u.begin());
  m.peak_value = y[ipeak];
  m.peak_time_s = t[ipeak] - t0;
  m.overshoot_pct = std::max(0.0, 100.0 * (u[ipeak] - 1.0));
  std::size_t last_out = u.size();  // index of the last sample outside the band
  for (std::size_t i = u.size(); i-- > 0;) {
    if (std::fabs(u[i] - 1.0) > o.settling_band) {
      last_out = i;
      break;
    }
  }
  if (last_out == u.size()) {
    m.settling_time_s = 0.0;
    m.settled = true;
  } else if (last_out + 1 >= u.size()) {
    m.settling_time_s = duration;
    m.settled = false;
  } else {
    // Interpolate where |u - 1| comes back to the band between last_out and last_out + 1.
    const double a = std::fabs(u[last_out] - 1.0), b = std::fabs(u[last_out + 1] - 1.0);
    const double f = a > b ? (a - o.settling_band) / (a - b) : 1.0;
    m.settling_time_s = t[last_out] + f * (t[last_out + 1] - t[last_out]) - t0;
    m.settled = true;
  }
  m.ok = true;
  return m;
}

}  // namespace calibration
}  // namespace imu_fusion
