// A small deterministic simulation of an RC-aircraft flight for the altitude tests:
// true altitude, barometer, board temperature, GPS and vertical acceleration.
//
// Profile: 30 s on the ground at 250 m MSL, climb at 2 m/s to 490 m, cruise with
// +-5 m undulations, descent back to 250 m from 600 s, on the ground from 780 s.
// Barometer (25 Hz): ISA pressure of the true altitude under a sea-level pressure
// that falls 1 hPa per 10 minutes (weather), a board heating from 20 to 35 degC
// that lowers the reading by heating_coeff_pa_per_k per kelvin above 20 degC, and
// 0.3 m white noise. GPS (gps_rate_hz): white vertical noise uere_m * VDOP with
// VDOP = 1.5 HDOP, HDOP 1.0 with bursts to 4 (200..230 s, 700..720 s), reported
// variance (uere VDOP)^2, an optional outage and an optional jump. IMU (100 Hz):
// vertical acceleration with 0.05 m/s^2 noise and a 0.02 m/s^2 bias. GPS fixes
// can reach the estimator gps_delivery_delay_s after their stamp (after later
// barometer samples), as with a receiver that reports an epoch late. Optionally the
// GPS error also has a Gauss-Markov part (gps_walk_m, time constant gps_walk_tau_s,
// as the virtual board's GPS and real receivers: the error of one minute is not
// averaged away by more fixes) and reports its sigma gps_reported_sigma_factor
// times the white part's (a receiver's VDOP-based sigma is conservative).
#ifndef BARO_ALTITUDE_TEST_FLIGHT_SIMULATION_H
#define BARO_ALTITUDE_TEST_FLIGHT_SIMULATION_H

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "baro_altitude/isa_atmosphere.h"

namespace baro_altitude_test {

struct SimConfig {
  double duration_s = 900.0;
  double start_altitude_m = 250.0;
  double baro_rate_hz = 25.0;
  double gps_rate_hz = 5.0;
  double imu_rate_hz = 100.0;
  double baro_noise_m = 0.3;
  double weather_pa_per_s = -100.0 / 600.0;  // 1 hPa in 10 minutes
  double heating_coeff_pa_per_k = 2.5;       // 15 K of heating: about 3 m of baro error
  double uere_m = 2.0;
  double outage_start_s = -1.0, outage_end_s = -1.0;
  double jump_start_s = -1.0, jump_end_s = -1.0, jump_m = 50.0;
  double gps_delivery_delay_s = 0.0;  // a fix reaches the estimator this long after its stamp
  double gps_walk_m = 0.0;             // stationary sigma of the Gauss-Markov error (0: none, no draws)
  double gps_walk_tau_s = 60.0;
  double gps_reported_sigma_factor = 1.0;
  double gps_latency_s = 0.0;          // a fix describes the altitude this long before its stamp
  double heating_k = 15.0, heating_tau_s = 150.0;  // board temperature rise from 20 degC, time constant
  unsigned seed = 42;
};

enum class EventType { kPressure, kTemperature, kGps, kAccel };

struct Event {
  EventType type;
  int64_t t_us;
  double value;     // Pa, degC, m (GPS MSL), m/s^2
  double variance;  // GPS vertical variance, m^2
  double hdop;
};

struct TruthSample {
  double t_s, altitude_m, speed_mps;
};

class FlightSimulation {
 public:
  explicit FlightSimulation(const SimConfig& c = SimConfig()) : c_(c) { run(); }
  const std::vector<Event>& events() const { return events_; }
  const std::vector<TruthSample>& truth() const { return truth_; }  // at 1 kHz
  const SimConfig& config() const { return c_; }

  // True altitude at time t (nearest 1 ms sample).
  double altitudeAt(double t_s) const { return truth_[index(t_s)].altitude_m; }
  double speedAt(double t_s) const { return truth_[index(t_s)].speed_mps; }
  double boardTemperatureC(double t_s) const {
    return 20.0 + c_.heating_k * (1.0 - std::exp(-t_s / c_.heating_tau_s));
  }
  static double hdopAt(double t_s) {
    return ((t_s >= 200.0 && t_s < 230.0) || (t_s >= 700.0 && t_s < 720.0)) ? 4.0 : 1.0;
  }

 private:
  size_t index(double t_s) const {
    long i = std::lround(t_s * 1000.0);
    if (i < 0) i = 0;
    if (i >= static_cast<long>(truth_.size())) i = static_cast<long>(truth_.size()) - 1;
    return static_cast<size_t>(i);
  }

  // Commanded vertical speed with 5 s cosine ramps between segments, and the cruise undulation.
  static double ramp(double t, double t0, double v0, double v1) {
    if (t <= t0) return v0;
    if (t >= t0 + 5.0) return v1;
    return v0 + (v1 - v0) * 0.5 * (1.0 - std::cos(M_PI * (t - t0) / 5.0));
  }
  static double commandedSpeed(double t) {
    double v = ramp(t, 30.0, 0.0, 2.0);           // climb 240 m in 120 s
    v = ramp(t, 150.0, v, 0.0);
    if (t > 160.0 && t < 580.0) v += 5.0 * 2.0 * M_PI / 60.0 * std::sin(2.0 * M_PI * (t - 160.0) / 60.0);
    v = ramp(t, 600.0, v, -240.0 / 180.0);
    v = ramp(t, 780.0, v, 0.0);
    return v;
  }

  void run() {
    std::mt19937 rng(c_.seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    const double dt = 1e-3;
    const int steps = static_cast<int>(c_.duration_s / dt) + 1;
    truth_.reserve(steps);
    double h = c_.start_altitude_m, v_prev = commandedSpeed(0.0);
    // A constant climb-rate ramp error in the 240 m profile is corrected at the end.
    const long baro_every = std::lround(1000.0 / c_.baro_rate_hz);
    const long gps_every = std::lround(1000.0 / c_.gps_rate_hz);
    const long imu_every = std::lround(1000.0 / c_.imu_rate_hz);
    const long temp_every = 1000;  // 1 Hz temperature
    std::vector<Event> pending_gps;  // fixes stamped but not yet delivered
    const int64_t delay_us = static_cast<int64_t>(c_.gps_delivery_delay_s * 1e6);
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      const double v = commandedSpeed(t);
      const double a = (v - v_prev) / dt;
      if (k > 0) h += 0.5 * (v + v_prev) * dt;
      v_prev = v;
      truth_.push_back({t, h, v});
      const int64_t t_us = static_cast<int64_t>(k) * 1000;
      while (!pending_gps.empty() && pending_gps.front().t_us + delay_us <= t_us) {
        events_.push_back(pending_gps.front());
        pending_gps.erase(pending_gps.begin());
      }
      if (k % imu_every == 0) {
        events_.push_back({EventType::kAccel, t_us, a + 0.02 + 0.05 * n01(rng), 0.0, 0.0});
      }
      if (k % temp_every == 0) {
        events_.push_back({EventType::kTemperature, t_us, boardTemperatureC(t), 0.0, 0.0});
      }
      if (k % baro_every == 0) {
        const double qnh = baro_altitude::isa::kSeaLevelPressurePa + c_.weather_pa_per_s * t;
        const double h_noisy = h + c_.baro_noise_m * n01(rng);
        double p = baro_altitude::isa::pressureFromAltitude(h_noisy, qnh, 0.0, baro_altitude::isa::kSeaLevelTemperatureK);
        p -= c_.heating_coeff_pa_per_k * (boardTemperatureC(t) - 20.0);
        events_.push_back({EventType::kPressure, t_us, p, 0.0, 0.0});
      }
      if (k % gps_every == 0) {
        const bool out = t >= c_.outage_start_s && t < c_.outage_end_s;
        if (!out) {
          const double hdop = hdopAt(t);
          const double sigma = c_.uere_m * 1.5 * hdop;
          const long lag = std::lround(c_.gps_latency_s * 1000.0);
          const double h_epoch = k >= lag ? truth_[k - lag].altitude_m : truth_.front().altitude_m;
          double z = h_epoch + sigma * n01(rng);
          if (c_.gps_walk_m > 0.0) {
            const double phi = std::exp(-1.0 / (c_.gps_rate_hz * c_.gps_walk_tau_s));
            gps_walk_ = first_walk_ ? c_.gps_walk_m * n01(rng)
                                    : phi * gps_walk_ + c_.gps_walk_m * std::sqrt(1.0 - phi * phi) * n01(rng);
            first_walk_ = false;
            z += gps_walk_;
          }
          if (t >= c_.jump_start_s && t < c_.jump_end_s) z += c_.jump_m;
          const double reported = c_.gps_reported_sigma_factor * sigma;
          pending_gps.push_back({EventType::kGps, t_us, z, reported * reported, hdop});
        }
      }
    }
  }

  SimConfig c_;
  double gps_walk_ = 0.0;
  bool first_walk_ = true;
  std::vector<Event> events_;
  std::vector<TruthSample> truth_;
};

}  // namespace baro_altitude_test

#endif  // BARO_ALTITUDE_TEST_FLIGHT_SIMULATION_H
