// Step-response figures of an angle time series, to tune the orientation filter's
// Kp/Ki the way the thesis did (3.4.4, figures 9-11: the filter starts from a wrong
// estimate while the board rests at roll 92 deg, and converges).
//   initial: the first value (or given); final: mean of the last final_window_fraction
//   of the duration (or given); amplitude = final - initial.
//   rise time: from the first crossing of initial + rise_low * amplitude to the first
//     crossing of initial + rise_high * amplitude (10-90 % by default), interpolated.
//   overshoot: largest excursion beyond final, in the step's direction, in % of |amplitude|.
//   settling time: from the step start (first sample) to the moment after which the
//     response stays within settling_band * |amplitude| of final (2 % by default).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace imu_fusion {
namespace calibration {

struct StepMetricsOptions {
  double rise_low = 0.1;
  double rise_high = 0.9;
  double settling_band = 0.02;
  double final_window_fraction = 0.1;
  double initial_value = std::numeric_limits<double>::quiet_NaN();  // NaN: first sample
  double final_value = std::numeric_limits<double>::quiet_NaN();  // NaN: mean over the final window
  double min_amplitude = 1e-9;            // below: no step
};

struct StepMetrics {
  bool ok = false;
  std::string error;
  double initial = 0.0, final = 0.0, amplitude = 0.0;
  double rise_time_s = 0.0;
  double overshoot_pct = 0.0;
  double peak_value = 0.0;
  double peak_time_s = 0.0;     // from the step start
  double settling_time_s = 0.0; // from the step start
  bool settled = false;         // the last samples are inside the band
};

StepMetrics computeStepMetrics(const std::vector<double>& t_s, const std::vector<double>& value,
                               const StepMetricsOptions& options = StepMetricsOptions());

}  // namespace calibration
}  // namespace imu_fusion
