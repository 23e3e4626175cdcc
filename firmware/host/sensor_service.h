// The sensor server's core, without I/O: parses the firmware's register transactions
// (emu_link.h), serves them from the four chip models, and keeps the models fed by the
// virtual board's sensor models (imu_board_driver/src/sim: the simulated flight,
// noise, biases, hard/soft iron, barometer drift) in raw counts; BMP085's UT/UP come
// from the true pressure and temperature through the inverted compensation. A
// malformed request is refused with a kBusError response (when its header gave a
// sequence number) or skipped, and counted; nothing a client sends can crash it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "chip_models.h"
#include "firmware/emu_link.h"

namespace imu_board {
namespace sim {
class FlightTrajectory;
class Geodesy;
class SensorSuite;
}  // namespace sim
}  // namespace imu_board

namespace firmware {
namespace model {

struct ServiceConfig {
  uint64_t unit = 1;       // the virtual board's hardware unit (fixed sensor errors)
  uint64_t seed = 1;       // noise
  bool simulate = true;    // false: the models keep what the caller sets (tests)
  double imu_rate_hz = 400.0;
};

struct ServiceCounters {
  uint64_t requests = 0;
  uint64_t refused = 0;       // malformed requests answered with kBusError
  uint64_t nacked = 0;        // requests to an absent / silenced chip
  uint64_t samples = 0;       // IMU samples drawn from the sensor models
};

class SensorService {
 public:
  explicit SensorService(const ServiceConfig& config);
  ~SensorService();

  // Bytes from the firmware at time t_s since start; the responses are appended to out.
  void receive(const uint8_t* data, size_t n, double t_s, std::vector<uint8_t>& out);
  // "silence <accel|gyro|mag|baro>" / "answer <...>": a chip stops / starts answering.
  bool control(const std::string& line);

  Adxl345Model accel;
  Itg3200Model gyro;
  Hmc5883lModel mag;
  Bmp085Model baro;
  const ServiceCounters& counters() const { return counters_; }
  const emu::ParserCounters& parserCounters() const { return parser_.counters(); }

 private:
  void handle(const emu::Request& r, double t_s, std::vector<uint8_t>& out);
  void refuse(uint8_t seq, std::vector<uint8_t>& out);
  void simulate(double t_s);

  ServiceConfig config_;
  ModelBus bus_{accel, gyro, mag, baro};
  emu::RequestParser parser_;
  ServiceCounters counters_;
  std::unique_ptr<imu_board::sim::FlightTrajectory> trajectory_;
  std::unique_ptr<imu_board::sim::Geodesy> geodesy_;
  std::unique_ptr<imu_board::sim::SensorSuite> sensors_;
  double last_sample_s_ = -1.0, next_mag_s_ = 0.0, next_baro_s_ = 0.0;
};

}  // namespace model
}  // namespace firmware
