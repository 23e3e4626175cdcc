// Kalman filter for altitude from barometer, GPS and (optionally) vertical acceleration.
//
// State x = [h, v, b, d, g]:
//   h  altitude above mean sea level, m (positive up)
//   v  vertical speed, m/s
//   b  barometer bias, m: what the barometer altitude reads above the truth
//      (weather: 1 hPa is about 8.3 m; the sensor's heating drift)
//   d  rate of the barometer bias, m/s (a weather front or a warming board
//      drifts steadily for minutes; carrying the rate lets the filter bridge a
//      GPS outage without letting the trend through)
//   g  the GPS's correlated vertical error, m: what the fix reads above the truth
//      apart from its white noise (see below)
// Process (continuous white noise, discretised exactly for the constant-velocity
// and constant-rate blocks):
//   h' = v,  v' = a + w_a,  b' = d + w_b,  d' = w_d,  g' = -g / tau_g + w_g
// where a is the measured vertical acceleration (IMU, ENU, gravity removed) when
// given, else 0 and w_a is the manoeuvre noise. Spectral densities: q_a = s_a^2
// (m^2/s^3), q_b = s_b^2 (m^2/s), q_d = s_d^2 (m^2/s^3).
// The GPS error g is a first-order Gauss-Markov process (discretised exactly:
// g <- phi g, phi = exp(-dt/tau_g), Q_gg = s_g^2 (1 - phi^2)) whose stationary
// variance s_g^2 is gps_error_correlated_fraction of the fix's reported vertical
// variance; the rest of that variance is the fix's white noise. A receiver's
// vertical error is mostly slow (residual ionospheric and tropospheric delay,
// ephemeris and clock errors, multipath over a changing geometry): Brown & Hwang
// ("Introduction to Random Signals and Applied Kalman Filtering") and Groves
// ("Principles of GNSS, Inertial, and Multisensor Integrated Navigation
// Systems") model it as first-order Gauss-Markov, with correlation times from
// about a minute (multipath, geometry) to tens of minutes (atmosphere, orbit and
// clock); consumer receivers smooth their output besides. Taken as white, N
// fixes a minute apart would pin their mean to sigma/sqrt(N) and the filter
// would move the barometer's bias onto the GPS's wander; with g the mean of the
// fixes within tau_g is worth about one fix, and only a drift that outlasts
// tau_g (weather, heating) is handed to the GPS.
// Measurements (scalar, sequential):
//   barometer: z = h + b,      R = s_baro^2
//   GPS:       z = h + g,      R = (1 - fraction) x the fix's variance (VDOP-based), gated by the
//              normalised innovation squared y^2/S against a chi-square bound
//              (1 DOF). When the caller decides that the GPS has disagreed for
//              too long (AltitudeEstimator: gps_reacquire_after_s of rejections
//              in a row) it passes force_accept: the filter concludes that it,
//              not the GPS, is wrong, inflates the altitude and bias variances
//              by y^2 and takes the fix.
// Fixed-size state, no heap, no exceptions: builds for the Cortex-M4F.
#ifndef BARO_ALTITUDE_KALMAN_ALTITUDE_H
#define BARO_ALTITUDE_KALMAN_ALTITUDE_H

#include "baro_altitude/scalar_math.h"

namespace baro_altitude {

template <typename Scalar>
struct KalmanAltitudeConfig {
  Scalar accel_noise_density = Scalar(1.0);       // s_a without IMU, m/s^2/sqrt(Hz)
  Scalar imu_accel_noise_density = Scalar(0.35);  // s_a with IMU acceleration input, m/s^2/sqrt(Hz)
  Scalar bias_noise_density = Scalar(0.02);       // s_b, m/sqrt(s)
  Scalar bias_rate_noise_density = Scalar(0.0003);  // s_d, m/s/sqrt(s)
  Scalar baro_stddev_m = Scalar(0.5);             // s_baro, m
  Scalar initial_altitude_stddev_m = Scalar(1.0);
  Scalar initial_speed_stddev_mps = Scalar(1.0);
  Scalar initial_bias_stddev_m = Scalar(10.0);
  Scalar initial_bias_rate_stddev_mps = Scalar(0.003);
  Scalar gps_gate_chi2 = Scalar(9.0);             // y^2/S above this rejects a fix (3 sigma)
  // GPS correlated error g: time constant tau_g (s; <= 0: no such state, fixes white)
  // and the share of the fix's reported vertical variance that is g's stationary
  // variance (0..1; 0: fixes white).
  Scalar gps_error_tau_s = Scalar(120.0);
  Scalar gps_error_correlated_fraction = Scalar(0);  // off: see the README for why (config/altitude.yaml: 0.1)
  Scalar max_bias_m = Scalar(500.0);              // hard bound on |b| (sanity)
};

enum class GpsUpdateResult : unsigned char { kAccepted, kRejected, kReacquired, kInvalid };

template <typename Scalar>
class KalmanAltitude {
 public:
  static constexpr int kN = 5;
  enum Index { kH = 0, kV = 1, kB = 2, kD = 3, kG = 4 };

  explicit KalmanAltitude(const KalmanAltitudeConfig<Scalar>& config = KalmanAltitudeConfig<Scalar>())
      : config_(config) { reset(); }

  // Switching the GPS error model off drops g (its row and column to zero), so
  // that the filter is the four-state one again.
  void setConfig(const KalmanAltitudeConfig<Scalar>& config) {
    config_ = config;
    if (gpsErrorModelled()) return;
    x_[kG] = Scalar(0);
    for (int i = 0; i < kN; ++i) P_[i][kG] = P_[kG][i] = Scalar(0);
    gps_error_variance_m2_ = Scalar(0);
  }
  const KalmanAltitudeConfig<Scalar>& config() const { return config_; }

  void reset() {
    for (int i = 0; i < kN; ++i) {
      x_[i] = Scalar(0);
      for (int j = 0; j < kN; ++j) P_[i][j] = Scalar(0);
    }
    initialized_ = false;
    gps_error_variance_m2_ = Scalar(0);
    consecutive_rejections_ = 0;
    rejected_count_ = 0;
  }

  // Start at altitude h (with its variance), speed 0 and bias 0. The bias starts
  // "closed" (no uncertainty): until a second, absolute source is there it is not
  // observable, and an open bias would let a climb be read as barometer drift.
  void initialize(Scalar altitude_m, Scalar altitude_variance_m2) {
    reset();
    x_[kH] = altitude_m;
    P_[kH][kH] = altitude_variance_m2;
    P_[kV][kV] = config_.initial_speed_stddev_mps * config_.initial_speed_stddev_mps;
    initialized_ = true;
  }

  // Give the bias and its rate their initial uncertainty: called once the
  // barometer and the GPS are both in use, so that the GPS can pull the bias.
  // Until then the filter took b = 0 and d = 0, so what the barometer has told it
  // is the sum h + b (and its rate v + d), not h: the opened uncertainty is how
  // that sum splits, b = +e and h = -e (d = +r, v = -r), which leaves the
  // barometer's sum exactly as well known as before. Opening P_bb alone (as this
  // did until 2026-12) claimed h was still known to the barometer's centimetres:
  // the next barometer sample then had a gain of ~1 on b and set the bias to
  // that one sample's noise (0.1-0.3 m), which the GPS, a hundred times weaker,
  // could not move back; the fused altitude carried that offset all flight.
  void openBias() { openBias(config_.initial_bias_stddev_m, config_.initial_bias_rate_stddev_mps); }
  void openBias(Scalar level_stddev_m, Scalar rate_stddev_mps) {
    const Scalar vl = level_stddev_m * level_stddev_m;
    const Scalar vr = rate_stddev_mps * rate_stddev_mps;
    P_[kH][kH] += vl;
    P_[kB][kB] += vl;
    P_[kH][kB] -= vl;
    P_[kB][kH] -= vl;
    P_[kV][kV] += vr;
    P_[kD][kD] += vr;
    P_[kV][kD] -= vr;
    P_[kD][kV] -= vr;
  }

  // The barometer's level was set from the GPS's mean (kGps reference): its error is the
  // GPS's correlated error g of that time. Open the bias level with g's variance and
  // fully correlated with g (b = g then, h = sum - b), so that the level is learnt only
  // as fast as g decorrelates from it (tau_g), not from the next fixes' repetition of the
  // same error. Without the g state: openBias(0, rate) (the level stays).
  void openBiasAtGpsLevel(Scalar rate_stddev_mps) {
    const Scalar vl = gps_error_variance_m2_ > Scalar(0) ? P_[kG][kG] : Scalar(0);
    openBias(scalarSqrt(vl), rate_stddev_mps);
    if (!(vl > Scalar(0))) return;
    P_[kB][kG] += vl;
    P_[kG][kB] += vl;
    P_[kH][kG] -= vl;
    P_[kG][kH] -= vl;
  }

  bool initialized() const { return initialized_; }

  // Move the altitude (a new reference level), nothing else.
  void shiftAltitude(Scalar delta_m) { x_[kH] += delta_m; }

  // Propagate by dt seconds. accel_up_mps2 is the vertical acceleration input
  // (gravity removed); pass have_accel=false when there is none.
  void predict(Scalar dt_s, Scalar accel_up_mps2, bool have_accel) {
    if (!initialized_ || !(dt_s > Scalar(0))) return;
    const Scalar dt = dt_s, dt2 = dt * dt, dt3 = dt2 * dt;
    const Scalar a = have_accel ? accel_up_mps2 : Scalar(0);
    x_[kH] += x_[kV] * dt + Scalar(0.5) * a * dt2;
    x_[kV] += a * dt;
    x_[kB] += x_[kD] * dt;
    // GPS error: decays towards 0 with tau_g (not yet there before the first fix).
    const bool gm = gpsErrorModelled() && gps_error_variance_m2_ > Scalar(0);
    const Scalar phi = gm ? scalarExp(-dt / config_.gps_error_tau_s) : Scalar(1);
    x_[kG] *= phi;

    // P <- F P F^T with F = blockdiag([[1, dt], [0, 1]], [[1, dt], [0, 1]], phi).
    // Apply F on the left (rows) and then on the right (columns). Without g
    // (not modelled, or no fix yet) its row and column are zero: skipped.
    // (Fixed loop bounds: the compiler unrolls them.)
    for (int j = 0; j < kG; ++j) {
      P_[kH][j] += dt * P_[kV][j];
      P_[kB][j] += dt * P_[kD][j];
    }
    for (int i = 0; i < kG; ++i) {
      P_[i][kH] += dt * P_[i][kV];
      P_[i][kB] += dt * P_[i][kD];
    }
    if (gm) {
      P_[kH][kG] += dt * P_[kV][kG];
      P_[kB][kG] += dt * P_[kD][kG];
      P_[kG][kH] += dt * P_[kG][kV];
      P_[kG][kB] += dt * P_[kG][kD];
      for (int j = 0; j < kN; ++j) P_[kG][j] *= phi;
      for (int i = 0; i < kN; ++i) P_[i][kG] *= phi;
      P_[kG][kG] += gps_error_variance_m2_ * (Scalar(1) - phi * phi);
    }
    // Exact discretisation of white-noise acceleration / bias rate.
    const Scalar sa = have_accel ? config_.imu_accel_noise_density : config_.accel_noise_density;
    const Scalar qa = sa * sa;
    const Scalar qd = config_.bias_rate_noise_density * config_.bias_rate_noise_density;
    const Scalar qb = config_.bias_noise_density * config_.bias_noise_density;
    P_[kH][kH] += qa * dt3 / Scalar(3);
    P_[kH][kV] += qa * dt2 / Scalar(2);
    P_[kV][kH] += qa * dt2 / Scalar(2);
    P_[kV][kV] += qa * dt;
    P_[kB][kB] += qd * dt3 / Scalar(3) + qb * dt;
    P_[kB][kD] += qd * dt2 / Scalar(2);
    P_[kD][kB] += qd * dt2 / Scalar(2);
    P_[kD][kD] += qd * dt;
  }

  // Barometer altitude (MSL, through its reference), variance from the config.
  // lag_s > 0: the sample is that much older than the state (another sensor's
  // later stamp moved the state on); it is compared with (h + b) at its own time:
  // H = [1 -lag 1 -lag].
  void updateBaro(Scalar baro_altitude_m, Scalar lag_s = Scalar(0)) {
    if (!initialized_) return;
    const Scalar r = config_.baro_stddev_m * config_.baro_stddev_m;
    const Scalar y = baro_altitude_m - (x_[kH] - lag_s * x_[kV] + x_[kB] - lag_s * x_[kD]);
    Scalar ph[kN];
    for (int i = 0; i < kN; ++i) ph[i] = P_[i][kH] + P_[i][kB] - lag_s * (P_[i][kV] + P_[i][kD]);  // P H^T
    const Scalar s = ph[kH] + ph[kB] - lag_s * (ph[kV] + ph[kD]) + r;
    applyUpdate(ph, s, y);
    const Scalar mb = config_.max_bias_m;
    if (x_[kB] > mb) x_[kB] = mb;
    if (x_[kB] < -mb) x_[kB] = -mb;
  }

  // GPS altitude MSL with its (reported, total) variance. The fix is gated by
  // the innovation unless force_accept (re-acquisition after a long
  // disagreement). lag_s > 0: the fix is that much older than the state (it
  // arrives after later barometer samples); it is compared with the altitude
  // then plus the GPS error, h - v lag + g: H = [1 -lag 0 0 1] (g moves by
  // lag/tau_g of itself in that time: neglected).
  GpsUpdateResult updateGps(Scalar gps_altitude_m, Scalar variance_m2, bool force_accept = false,
                            Scalar lag_s = Scalar(0)) {
    if (!initialized_ || !(variance_m2 > Scalar(0))) return GpsUpdateResult::kInvalid;
    const Scalar r_white = splitGpsVariance(variance_m2);
    const Scalar y = gps_altitude_m - (x_[kH] - lag_s * x_[kV] + x_[kG]);
    Scalar ph[kN];
    for (int i = 0; i < kN; ++i) ph[i] = P_[i][kH] - lag_s * P_[i][kV] + P_[i][kG];
    Scalar s = ph[kH] - lag_s * ph[kV] + ph[kG] + r_white;
    GpsUpdateResult result = GpsUpdateResult::kAccepted;
    last_gps_nis_ = y * y / s;
    if (last_gps_nis_ > config_.gps_gate_chi2) {
      ++rejected_count_;
      ++consecutive_rejections_;
      if (!force_accept) return GpsUpdateResult::kRejected;
      // The GPS has disagreed for long enough: it is the filter that is off
      // (e.g. a wrong start altitude). Open up altitude and bias and take it.
      --rejected_count_;
      P_[kH][kH] += y * y;
      P_[kB][kB] += y * y;
      for (int i = 0; i < kN; ++i) ph[i] = P_[i][kH] - lag_s * P_[i][kV] + P_[i][kG];
      s = ph[kH] - lag_s * ph[kV] + ph[kG] + r_white;
      result = GpsUpdateResult::kReacquired;
    }
    consecutive_rejections_ = 0;
    applyUpdate(ph, s, y);
    return result;
  }

  // Accessors (SI units).
  Scalar altitude() const { return x_[kH]; }
  Scalar verticalSpeed() const { return x_[kV]; }
  Scalar baroBias() const { return x_[kB]; }
  Scalar baroBiasRate() const { return x_[kD]; }
  Scalar gpsError() const { return x_[kG]; }
  bool gpsErrorModelled() const {
    return config_.gps_error_tau_s > Scalar(0) && config_.gps_error_correlated_fraction > Scalar(0);
  }
  Scalar variance(int i) const { return P_[i][i]; }
  Scalar covariance(int i, int j) const { return P_[i][j]; }
  unsigned rejectedCount() const { return rejected_count_; }
  unsigned consecutiveRejections() const { return consecutive_rejections_; }
  Scalar lastGpsNis() const { return last_gps_nis_; }

 private:
  // Splits a fix's reported variance into g's stationary variance and the white
  // rest (returned). The first fix opens g with its stationary variance (g is
  // independent of everything the filter knows yet); a fix reporting a worse
  // accuracy than the last (VDOP up: fewer or lower satellites) adds the growth to
  // P_gg at once, since the new geometry's error is there now, not after tau_g. A
  // better one lets P_gg decay through the process instead.
  Scalar splitGpsVariance(Scalar variance_m2) {
    if (!gpsErrorModelled()) return variance_m2;
    Scalar f = config_.gps_error_correlated_fraction;
    if (f > Scalar(0.99)) f = Scalar(0.99);  // keep a white part: s > 0 even with P_hh, P_gg -> 0
    const Scalar stationary = f * variance_m2;
    if (stationary > gps_error_variance_m2_) P_[kG][kG] += stationary - gps_error_variance_m2_;
    gps_error_variance_m2_ = stationary;
    return variance_m2 - stationary;
  }

  // x += K y, P -= K (H P) with K = P H^T / s; ph = P H^T (= (H P)^T, P symmetric).
  // g without its model (or before the first fix) has a zero row and column and
  // is skipped: the filter is then the four-state one, bit for bit.
  void applyUpdate(const Scalar (&ph)[kN], Scalar s, Scalar y) {
    if (gps_error_variance_m2_ > Scalar(0))
      applyUpdateN<kN>(ph, s, y);
    else
      applyUpdateN<kG>(ph, s, y);
  }
  template <int n>
  void applyUpdateN(const Scalar (&ph)[kN], Scalar s, Scalar y) {
    if (!(s > Scalar(0)) || !isFinite(y)) return;
    Scalar k[kN];
    for (int i = 0; i < n; ++i) k[i] = ph[i] / s;
    for (int i = 0; i < n; ++i) x_[i] += k[i] * y;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P_[i][j] -= k[i] * ph[j];
    // Keep P symmetric with a positive diagonal despite rounding (float on the MCU).
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const Scalar m = Scalar(0.5) * (P_[i][j] + P_[j][i]);
        P_[i][j] = m;
        P_[j][i] = m;
      }
      P_[i][i] = clampMin(P_[i][i], Scalar(1e-9));
    }
  }

  KalmanAltitudeConfig<Scalar> config_;
  Scalar x_[kN];
  Scalar P_[kN][kN];
  bool initialized_ = false;
  unsigned consecutive_rejections_ = 0;
  unsigned rejected_count_ = 0;
  Scalar last_gps_nis_ = Scalar(0);
  Scalar gps_error_variance_m2_ = Scalar(0);  // g's stationary variance from the last fix (0: no fix yet)
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_KALMAN_ALTITUDE_H
