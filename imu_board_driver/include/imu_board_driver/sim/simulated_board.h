// The virtual board driven by the simulated flight: samples the sensor models at the
// IMU rate (400 Hz), the magnetometer at 75 Hz and the barometer at about 30 Hz (a
// frame carries only the readings that are new since the previous frame), relays the
// GPS's NMEA sentences once a second in G frames, answers R1/R2/R3, G<count> (raw
// frames at 100 Hz) and S1/S0, and hands the truth of every sample to a callback.
#pragma once

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "imu_board_driver/sim/board_engine.h"
#include "imu_board_driver/sim/calibration_session.h"
#include "imu_board_driver/sim/earth_model.h"
#include "imu_board_driver/sim/flight_trajectory.h"
#include "imu_board_driver/sim/gps_model.h"
#include "imu_board_driver/sim/sensor_models.h"

namespace imu_board {
namespace sim {

struct SimulatedBoardConfig {
  // Which hardware unit is simulated: seeds what is fixed per board (the sensors' biases,
  // scale errors, hard and soft iron), while line.seed seeds what differs per run (noise,
  // GPS, faults). Unit 1 is the board config/virtual_board_calibration.yaml describes.
  uint64_t unit = 1;
  LineConfig line;
  FlightConfig flight;
  GeoConfig geo;
  SensorSuiteConfig sensors;
  GpsModelConfig gps;
  double imu_rate_hz = 400.0;
  double gather_rate_hz = 100.0;
  // Streamed frames carry the board's own estimate (cooked fields, from the truth) at this
  // rate, one group per frame in turn: q1..q4 + altP, latG/lonG/altG + hdop (not during
  // a GPS outage), px.. + vx.. (X north, Y east, Z up). 0: raw frames only.
  double cooked_rate_hz = 0.0;
  bool loop = false;  // fly again when the flight ends (each lap starts where the last landed)
  // Draw what a real board and its field hide (drawHidden below) over the settings above.
  bool hidden = false;
  // What the board does: the flight, or a calibration session (calibration_session.h).
  enum class Session { kFlight, kCalibration } session = Session::kFlight;
  CalibrationSessionConfig calibration_session;
};

// What a real board and its field hide, drawn over c (the defaults stay as they are when
// c.hidden is false). From the unit (the hardware): accelerometer and gyroscope
// cross-axis sensitivity (+-1 %), the gyro bias' temperature coefficient (+-0.02 deg/s
// per degC), the barometer's pressure-temperature coefficient (+-5 Pa/degC about a
// reference of 15-35 degC), a mounting misalignment of 0.5-1.5 deg about a random axis.
// From the seed (the day and the field): the site (latitude 44-54 N, longitude -5..30 E,
// 0-600 m MSL, geoid separation -30..60 m), the field (declination -12..15 deg, charted
// within +-0.5 deg of it, inclination 60-70 deg, 46-52 uT), the weather (QNH 995-1030 hPa,
// drift up to +-3 hPa/h), the board's warm-up (7-13 degC from 5-30 degC, time constant
// 60-240 s), the GPS (white 0.8 m and Gauss-Markov 1.2 m per unit HDOP, tau 60-300 s,
// vertical 1.7x, latency 0-0.2 s) and the heading on the ground; the flight has S-turns.
SimulatedBoardConfig drawHidden(const SimulatedBoardConfig& c);

// Everything true about one sensor sample.
struct TruthSample {
  double t_board_s = 0.0;   // since power-on
  double t_flight_s = 0.0;  // since the flight started (0 while waiting on the ground)
  uint32_t ts_us = 0;       // the board clock of the sample
  int32_t n = -1;           // n of the D frame that carried it, -1 if none was sent
  VehicleState state;       // in the local ENU frame of the start point
  double lat_deg = 0.0, lon_deg = 0.0, alt_ellipsoid_m = 0.0, alt_msl_m = 0.0;
  SensorTruth sensors;      // before noise, bias and scale errors, board axes
  double hdop = 0.0;
  bool gps_outage = false;
  int lap = 0;
};

class SimulatedBoard : public BoardEngine {
 public:
  explicit SimulatedBoard(const SimulatedBoardConfig& config);

  void runUntil(double t_s, OutputQueue& out) override;
  bool finished() const override;

  void setTruthCallback(std::function<void(const TruthSample&)> cb) { truth_cb_ = std::move(cb); }
  const TruthCalibration& truthCalibration() const { return sensors_.truthCalibration(); }
  // The true calibration (TruthCalibration::writeYaml) plus a world: block (site, field,
  // weather, warm-up, GPS errors): everything the stack is not told.
  void writeTruthYaml(std::ostream& out) const;
  // What a user knows of the field without surveying it: the charted magnetic declination,
  // as parameters for the orientation and navigation nodes (loaded over config/).
  void writeSiteYaml(std::ostream& out) const;
  const CalibrationSession& session() const { return session_; }
  // Length of what the board plays: the flight or the calibration session.
  double playDuration_s() const;
  const FlightTrajectory& trajectory() const { return trajectory_; }
  const Geodesy& geodesy() const { return geodesy_; }
  const GpsModel& gps() const { return gps_; }
  const SimulatedBoardConfig& config() const { return config_; }
  // Board time of the next sample.
  double nextTick_s() const { return tick_ / config_.imu_rate_hz; }

 private:
  struct PendingSentence {
    double at_s;
    uint16_t len;
    char text[kMaxPayloadLen + 1];
  };
  void handleCommands(double t_s, OutputQueue& out);
  VehicleState lapState(double t_flight_s, int& lap);
  void addRaw(DataFrameWriter& w, uint32_t ts, bool all);
  void addCooked(DataFrameWriter& w, const TruthSample& tr);
  void queueGps(const GpsFix& fix, double t_s);

  SimulatedBoardConfig config_;
  FlightTrajectory trajectory_;
  CalibrationSession session_;
  Geodesy geodesy_;
  SensorSuite sensors_;
  GpsModel gps_;
  std::function<void(const TruthSample&)> truth_cb_;

  uint64_t tick_ = 0;
  bool flight_started_ = false;
  double flight_start_s_ = 0.0;
  double next_mag_s_ = 0.0, next_baro_s_ = 0.0, next_gps_s_ = 0.0, next_cooked_s_ = 0.0;
  int cooked_group_ = 0;  // which group of cooked fields the next streamed frame carries
  RawImuCounts imu_{};
  RawMagCounts mag_{};
  RawBaro baro_{};
  bool mag_new_ = false, baro_new_ = false, have_mag_ = false, have_baro_ = false;
  uint32_t gather_left_ = 0;
  uint64_t gather_next_tick_ = 0, gather_decimation_ = 4;
  std::vector<Command> commands_;
  std::vector<int> requests_;  // R kinds to answer at the next tick
  std::vector<PendingSentence> sentences_;
  size_t sentence_head_ = 0;
  // lap transform
  Eigen::Vector3d lap_end_position_;   // where a lap ends, in its own frame
  double lap_yaw_change_rad_ = 0.0;    // heading change over a lap
  int lap_ = 0;
  Eigen::Vector3d lap_offset_ = Eigen::Vector3d::Zero();
  double lap_yaw_ = 0.0;
  TruthSample truth_;
  bool started_log_ = false;
  size_t session_phase_ = static_cast<size_t>(-1);  // last phase announced
};

}  // namespace sim
}  // namespace imu_board
