// Deterministic RC-aircraft flight with truth, for the navigation tests (ROS-free).
// Kinematic model: speed V, heading psi (ENU yaw of the velocity), flight-path angle
// gamma; coordinated turns (bank = atan(V psi_dot / g), no sideslip), so the body x axis
// follows the velocity. Sensors: IMU 400 Hz (noise, constant bias, accelerometer lever
// arm), magnetometer 75 Hz, baro 30 Hz (noise + drift), GPS 1 Hz (white + Gauss-Markov
// position error, velocity noise), optionally delivered late (receiver latency) and
// with the vertical velocity zeroed (NMEA has none).
#pragma once

#include "imu_fusion/navigation/local_datum.h"
#include "imu_fusion/navigation/nav_types.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace nav_sim {

using imu_fusion::navigation::Quat;
using imu_fusion::navigation::Vec3;

struct Truth {
  double t_s;
  Vec3 p_m, v_mps;
  Quat q;  // world <- body
};

struct Segment {
  double duration_s;
  double accel_mps2;     // dV/dt command
  double turn_rate_rps;  // dpsi/dt command (positive: left, CCW from above)
  double climb_angle_rad;
};

struct SimConfig {
  unsigned seed = 42;
  double imu_rate_hz = 400.0, mag_rate_hz = 75.0, baro_rate_hz = 30.0, gps_rate_hz = 1.0;
  double gravity_mps2 = 9.80665;
  double accel_noise_mps2 = 4e-3 * 9.80665;               // per sample
  double gyro_noise_density_rps_rthz = 0.03 * M_PI / 180;  // 0.03 deg/s/sqrt(Hz)
  Vec3 accel_bias_mps2 = Vec3(0.25, -0.30, 0.20);         // ~30 mg
  Vec3 gyro_bias_rps = Vec3(0.9, -1.0, 0.7) * M_PI / 180;  // ~1 deg/s
  Vec3 accel_lever_arm_m = Vec3(0.005, 0.003, 0.0);
  Vec3 field_enu_t = Vec3(19.5e-6 * std::sin(0.1), 19.5e-6 * std::cos(0.1), -46.0e-6);  // declination 0.1 rad
  double mag_noise_t = 0.3e-6;
  double baro_noise_m = 0.3;
  double baro_drift_mps = 0.01;        // 1 m per 100 s
  /// A board warming after power-on: the baro reads baro_heating_m * (1 - exp(-t / tau))
  /// too high (temperature rise x an unmeasured pressure coefficient, in metres).
  double baro_heating_m = 0.0, baro_heating_tau_s = 120.0;
  /// A step in the baro altitude from this time on (e.g. the baro node's reference
  /// moving), m; 0: none.
  double baro_step_m = 0.0, baro_step_t_s = 0.0;
  double geoid_separation_m = 40.0;    // ellipsoid - MSL
  double gps_white_h_m = 1.62, gps_white_v_m = 2.4;  // per axis
  double gps_gm_h_m = 0.7, gps_gm_v_m = 1.0, gps_gm_tau_s = 60.0;  // random-walk-like part
  double gps_gm_tau_v_s = -1.0;  ///< vertical time constant; <= 0: gps_gm_tau_s
  double gps_vel_noise_mps = 0.1;
  /// Fix and velocity describe the epoch but arrive (and are stamped) this much later,
  /// as a receiver's computation and output delay makes them (s).
  double gps_latency_s = 0.0;
  /// false: gps/vel's z is 0, as the NMEA bridge publishes it.
  bool gps_velocity_vertical = true;
  Vec3 gps_antenna_lever_arm_m = Vec3(0.2, 0.0, 0.1);
  double datum_lat_deg = 50.0614, datum_lon_deg = 19.9366, datum_alt_m = 260.0;
  double initial_heading_rad = 0.5;
  double rest_s = 8.0;
};

enum class EventType { kImu, kMag, kBaro, kGpsFix, kGpsVel };

struct Event {
  EventType type;
  double t_s;
  imu_fusion::navigation::ImuSample imu;
  imu_fusion::navigation::MagSample mag;
  imu_fusion::navigation::BaroAltitude baro;
  imu_fusion::navigation::GpsFix fix;
  imu_fusion::navigation::GpsVelocity vel;
  std::size_t truth_index;  // index of the truth at this time
};

/// A take-off, climb and rectangular-ish circuits with coordinated banked turns.
inline std::vector<Segment> defaultCircuit(int laps = 2) {
  std::vector<Segment> s;
  s.push_back({10.0, 1.8, 0.0, 0.0});   // take-off roll to 18 m/s
  s.push_back({20.0, 0.0, 0.0, 0.12});  // climb (~43 m)
  for (int i = 0; i < laps; ++i) {
    s.push_back({12.0, 0.0, 0.0, 0.0});
    s.push_back({10.0, 0.0, 0.5 * M_PI / 10.0, 0.0});  // 90 deg left turn
    s.push_back({8.0, 0.0, 0.0, 0.0});
    s.push_back({10.0, 0.0, 0.5 * M_PI / 10.0, 0.0});
    s.push_back({12.0, 0.1, 0.0, 0.0});
    s.push_back({8.0, -0.1, 0.5 * M_PI / 8.0, 0.0});   // tighter turn
    s.push_back({8.0, 0.0, 0.0, 0.0});
    s.push_back({8.0, 0.0, 0.5 * M_PI / 8.0, 0.0});
  }
  s.push_back({10.0, 0.0, 0.0, 0.0});
  return s;
}

class FlightSim {
 public:
  explicit FlightSim(const SimConfig& cfg, const std::vector<Segment>& segments = defaultCircuit())
      : cfg_(cfg) {
    datum_.set(cfg.datum_lat_deg, cfg.datum_lon_deg, cfg.datum_alt_m);
    generateTruth(segments);
    generateSensors();
  }

  const std::vector<Truth>& truth() const { return truth_; }
  const std::vector<Event>& events() const { return events_; }
  const SimConfig& config() const { return cfg_; }
  const imu_fusion::navigation::LocalDatum& datum() const { return datum_; }
  /// GPS antenna position error (m) of each fix, for the GPS-alone RMSE.
  const std::vector<Vec3>& gpsErrors() const { return gps_errors_; }
  double duration() const { return truth_.back().t_s; }

 private:
  static Quat attitude(double psi, double gamma, double roll) {
    return Quat(Eigen::AngleAxisd(psi, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(-gamma, Vec3::UnitY())) *
           Quat(Eigen::AngleAxisd(roll, Vec3::UnitX()));
  }

  void generateTruth(const std::vector<Segment>& segments) {
    const double dt = 1.0 / cfg_.imu_rate_hz;
    // Commands are smoothed by a first-order lag (tau 1 s) so rates and accelerations
    // are continuous, as a real aircraft's are.
    double V = 0.0, psi = cfg_.initial_heading_rad, gamma = 0.0;
    double accel_s = 0.0, turn_s = 0.0, gamma_cmd_s = 0.0;
    Vec3 p = Vec3::Zero();
    const double tau = 1.0;
    double t = 0.0;
    auto push = [&](double roll) {
      const Vec3 v(V * std::cos(gamma) * std::cos(psi), V * std::cos(gamma) * std::sin(psi), V * std::sin(gamma));
      truth_.push_back({t, p, v, attitude(psi, gamma, roll)});
    };
    std::vector<Segment> all;
    all.push_back({cfg_.rest_s, 0.0, 0.0, 0.0});
    all.insert(all.end(), segments.begin(), segments.end());
    push(0.0);
    for (const Segment& seg : all) {
      const int n = static_cast<int>(std::lround(seg.duration_s * cfg_.imu_rate_hz));
      for (int k = 0; k < n; ++k) {
        accel_s += (seg.accel_mps2 - accel_s) * dt / tau;
        turn_s += (seg.turn_rate_rps - turn_s) * dt / tau;
        // No climb before flying speed.
        const double gamma_cmd = V > 14.0 ? seg.climb_angle_rad : 0.0;
        gamma_cmd_s += (gamma_cmd - gamma_cmd_s) * dt / tau;
        const Vec3 v0(V * std::cos(gamma) * std::cos(psi), V * std::cos(gamma) * std::sin(psi), V * std::sin(gamma));
        V = std::max(0.0, V + accel_s * dt);
        psi += (V > 1.0 ? turn_s : 0.0) * dt;
        gamma += (gamma_cmd_s - gamma) * dt / tau;
        const Vec3 v1(V * std::cos(gamma) * std::cos(psi), V * std::cos(gamma) * std::sin(psi), V * std::sin(gamma));
        p += 0.5 * (v0 + v1) * dt;
        t += dt;
        // Coordinated: lift tilts towards the turn centre. Left turn (psi_dot > 0) ->
        // left wing down, negative roll in FLU.
        const double roll = std::atan2(-V * (V > 1.0 ? turn_s : 0.0), cfg_.gravity_mps2);
        push(roll);
      }
    }
  }

  void generateSensors() {
    std::mt19937 rng(cfg_.seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    auto nvec = [&]() { return Vec3(n01(rng), n01(rng), n01(rng)); };
    const double dt = 1.0 / cfg_.imu_rate_hz;
    const std::size_t N = truth_.size();
    const int mag_every = static_cast<int>(std::lround(cfg_.imu_rate_hz / cfg_.mag_rate_hz));
    const int baro_every = static_cast<int>(std::lround(cfg_.imu_rate_hz / cfg_.baro_rate_hz));
    const int gps_every = static_cast<int>(std::lround(cfg_.imu_rate_hz / cfg_.gps_rate_hz));
    Vec3 gm = Vec3::Zero();
    const double tau_v = cfg_.gps_gm_tau_v_s > 0.0 ? cfg_.gps_gm_tau_v_s : cfg_.gps_gm_tau_s;
    const Vec3 gm_phi(std::exp(-gps_every * dt / cfg_.gps_gm_tau_s), std::exp(-gps_every * dt / cfg_.gps_gm_tau_s),
                      std::exp(-gps_every * dt / tau_v));
    const Vec3 gm_sd(cfg_.gps_gm_h_m, cfg_.gps_gm_h_m, cfg_.gps_gm_v_m);
    gm = gm_sd.cwiseProduct(nvec());
    Vec3 w_prev = Vec3::Zero();
    const std::size_t gps_lag_samples = static_cast<std::size_t>(std::lround(cfg_.gps_latency_s * cfg_.imu_rate_hz));
    for (std::size_t k = 1; k + 1 < N; ++k) {
      const Truth& tr = truth_[k];
      // Body rate: from the attitude increments around k (central), and its derivative.
      const Vec3 w = bodyRate(k);
      const Vec3 wdot = k > 1 ? Vec3((w - w_prev) / dt) : Vec3::Zero();
      w_prev = w;
      const Vec3 a_world = (truth_[k + 1].v_mps - truth_[k - 1].v_mps) / (2.0 * dt);
      const Vec3 f_centre = tr.q.conjugate() * (a_world + Vec3(0, 0, cfg_.gravity_mps2));
      const Vec3& r = cfg_.accel_lever_arm_m;
      const Vec3 f_acc = f_centre + w.cross(w.cross(r)) + wdot.cross(r);

      Event e{};
      e.type = EventType::kImu;
      e.t_s = tr.t_s;
      e.truth_index = k;
      e.imu.t_s = tr.t_s;
      e.imu.accel_mps2 = f_acc + cfg_.accel_bias_mps2 + cfg_.accel_noise_mps2 * nvec();
      e.imu.gyro_rps = w + cfg_.gyro_bias_rps + cfg_.gyro_noise_density_rps_rthz / std::sqrt(dt) * nvec();
      events_.push_back(e);

      if (k % mag_every == 0) {
        Event m{};
        m.type = EventType::kMag;
        m.t_s = tr.t_s;
        m.truth_index = k;
        m.mag.t_s = tr.t_s;
        m.mag.field_t = tr.q.conjugate() * cfg_.field_enu_t + cfg_.mag_noise_t * nvec();
        m.mag.variance_t2 = cfg_.mag_noise_t * cfg_.mag_noise_t;
        events_.push_back(m);
      }
      if (k % baro_every == 0) {
        Event b{};
        b.type = EventType::kBaro;
        b.t_s = tr.t_s;
        b.truth_index = k;
        b.baro.t_s = tr.t_s;
        b.baro.altitude_msl_m = cfg_.datum_alt_m - cfg_.geoid_separation_m + tr.p_m.z() +
                                cfg_.baro_drift_mps * tr.t_s + cfg_.baro_noise_m * n01(rng);
        if (cfg_.baro_heating_m != 0.0)
          b.baro.altitude_msl_m += cfg_.baro_heating_m * (1.0 - std::exp(-tr.t_s / cfg_.baro_heating_tau_s));
        if (cfg_.baro_step_m != 0.0 && tr.t_s >= cfg_.baro_step_t_s) b.baro.altitude_msl_m += cfg_.baro_step_m;
        b.baro.variance_m2 = cfg_.baro_noise_m * cfg_.baro_noise_m;
        events_.push_back(b);
      }
      if (k % gps_every == 0 && k + gps_lag_samples + 1 < N) {
        // Measured at k, delivered (and stamped) at k + lag.
        const std::size_t k_out = k + gps_lag_samples;
        const double t_out = truth_[k_out].t_s;
        gm = gm_phi.cwiseProduct(gm) +
             (Vec3::Ones() - gm_phi.cwiseProduct(gm_phi)).cwiseSqrt().cwiseProduct(gm_sd.cwiseProduct(nvec()));
        const Vec3 white = Vec3(cfg_.gps_white_h_m, cfg_.gps_white_h_m, cfg_.gps_white_v_m).cwiseProduct(nvec());
        const Vec3 antenna = tr.p_m + tr.q * cfg_.gps_antenna_lever_arm_m;
        const Vec3 err = gm + white;
        gps_errors_.push_back(err);
        const Vec3 meas = antenna + err;
        Event g{};
        g.type = EventType::kGpsFix;
        g.t_s = t_out;
        g.truth_index = k_out;
        g.fix.t_s = t_out;
        datum_.toGeodetic(meas, &g.fix.latitude_deg, &g.fix.longitude_deg, &g.fix.altitude_m);
        g.fix.has_fix = true;
        g.fix.covariance_known = true;
        const double sh2 = cfg_.gps_white_h_m * cfg_.gps_white_h_m + cfg_.gps_gm_h_m * cfg_.gps_gm_h_m;
        const double sv2 = cfg_.gps_white_v_m * cfg_.gps_white_v_m + cfg_.gps_gm_v_m * cfg_.gps_gm_v_m;
        g.fix.covariance_enu_m2 = Vec3(sh2, sh2, sv2).asDiagonal();
        events_.push_back(g);

        Event v{};
        v.type = EventType::kGpsVel;
        v.t_s = t_out;
        v.truth_index = k_out;
        v.vel.t_s = t_out;
        v.vel.velocity_enu_mps = tr.v_mps + tr.q * w.cross(cfg_.gps_antenna_lever_arm_m) + cfg_.gps_vel_noise_mps * nvec();
        if (!cfg_.gps_velocity_vertical) v.vel.velocity_enu_mps.z() = 0.0;
        v.vel.variance_m2ps2 = cfg_.gps_vel_noise_mps * cfg_.gps_vel_noise_mps;
        events_.push_back(v);
      }
    }
    // Delayed GPS events into time order; at equal stamps the IMU sample comes first,
    // the rest keep their order (with no latency the order is unchanged).
    std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) {
      if (a.t_s != b.t_s) return a.t_s < b.t_s;
      return a.type == EventType::kImu && b.type != EventType::kImu;
    });
  }

  Vec3 bodyRate(std::size_t k) const {
    const double dt = truth_[k + 1].t_s - truth_[k - 1].t_s;
    const Quat dq = truth_[k - 1].q.conjugate() * truth_[k + 1].q;
    const Eigen::AngleAxisd aa(dq.normalized());
    return aa.axis() * aa.angle() / dt;
  }

  SimConfig cfg_;
  imu_fusion::navigation::LocalDatum datum_;
  std::vector<Truth> truth_;
  std::vector<Event> events_;
  std::vector<Vec3> gps_errors_;
};

}  // namespace nav_sim
