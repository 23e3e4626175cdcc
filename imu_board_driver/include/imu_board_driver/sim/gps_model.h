// The board's GPS (SkyTraq Venus638FLPx) at 1 Hz: position error that follows HDOP
// (white plus a slowly wandering Gauss-Markov part, vertical 1.5x worse), velocity
// noise, HDOP that varies slowly between its bounds, an optional outage window and an
// optional HDOP burst. Produces GpsFix records; nmea_writer.h turns them into text.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "imu_board_driver/sim/earth_model.h"
#include "imu_board_driver/sim/flight_trajectory.h"
#include "imu_board_driver/sim/nmea_writer.h"

namespace imu_board {
namespace sim {

struct GpsModelConfig {
  double rate_hz = 1.0;
  double latency_s = 0.05;             // first sentence this long after the epoch
  double sentence_spacing_s = 0.012;   // then one sentence every this
  // Per horizontal axis, per unit of HDOP: white and Gauss-Markov parts.
  // At the mean HDOP of 1.4: sqrt(1.2^2 + 0.4^2) * 1.4 = 1.77 m per axis, 2.5 m horizontal.
  double white_sigma_m_per_hdop = 1.2;
  double walk_sigma_m_per_hdop = 0.4;
  double walk_tau_s = 60.0;
  double vertical_factor = 1.5;        // altitude noise relative to horizontal
  double velocity_sigma_mps = 0.1;     // per axis
  double hdop_min = 1.0, hdop_max = 1.8;
  double outage_start_s = -1.0;        // flight time; < 0: the middle of the flight
  double outage_duration_s = 10.0;     // 0 disables the outage
  double hdop_burst_start_s = -1.0;    // flight time; < 0: no burst
  double hdop_burst_duration_s = 8.0;
  double hdop_burst_value = 6.0;
  double start_utc_s = 1434362400.0;   // 2015-06-15 10:00:00 UTC at board time 0
};

class GpsModel {
 public:
  GpsModel(const GpsModelConfig& config, const Geodesy& geodesy, uint64_t seed,
           double flight_duration_s);

  // The fix of the epoch at board time t_board for a state (flight time t_flight decides
  // the outage and burst windows). Advances the noise processes by one epoch.
  GpsFix fix(const VehicleState& state, double t_board_s, double t_flight_s);
  bool inOutage(double t_flight_s) const;
  double hdopAt(double t_flight_s) const;
  const GpsModelConfig& config() const { return config_; }
  // Error of the last fix (ENU, m) for tests.
  Eigen::Vector3d lastErrorEnu() const { return last_error_; }

 private:
  GpsModelConfig config_;
  const Geodesy& geodesy_;
  std::mt19937_64 rng_;
  double outage_start_s_;
  double hdop_phase_[2];
  Eigen::Vector3d walk_ = Eigen::Vector3d::Zero();  // unit-variance Gauss-Markov state
  bool first_ = true;
  Eigen::Vector3d last_error_ = Eigen::Vector3d::Zero();
  SatelliteInView sats_[12];
};

}  // namespace sim
}  // namespace imu_board
