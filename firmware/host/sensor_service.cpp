#include "sensor_service.h"

#include <cmath>

#include "imu_board_driver/sim/earth_model.h"
#include "imu_board_driver/sim/flight_trajectory.h"
#include "imu_board_driver/sim/sensor_models.h"

namespace firmware {
namespace model {

SensorService::SensorService(const ServiceConfig& config) : config_(config) {
  if (!config.simulate) return;
  using namespace imu_board::sim;
  trajectory_ = std::make_unique<FlightTrajectory>(FlightConfig());
  geodesy_ = std::make_unique<Geodesy>(GeoConfig());
  sensors_ = std::make_unique<SensorSuite>(SensorSuiteConfig(), config.unit, config.seed);
}

SensorService::~SensorService() = default;

void SensorService::simulate(double t_s) {
  // One sample of the flight at t_s: IMU counts every sample, the magnetometer and
  // barometer at their own rates, as the virtual board samples them.
  using namespace imu_board::sim;
  const double dt = last_sample_s_ < 0 ? 1.0 / config_.imu_rate_hz : std::max(1e-6, t_s - last_sample_s_);
  last_sample_s_ = t_s;
  const VehicleState s = trajectory_->stateAt(t_s);
  double lat = 0, lon = 0, h = 0;
  geodesy_->toGeodetic(s.position_enu_m, lat, lon, h);
  const SensorTruth truth = sensors_->truth(s, geodesy_->mslFromEllipsoid(h), t_s);
  const RawImuCounts imu = sensors_->imu(truth, dt, config_.imu_rate_hz);
  accel.setCounts(imu.ax, imu.ay, imu.az);
  gyro.setCounts(imu.gx, imu.gy, imu.gz);
  gyro.setTemperatureDegc(truth.temperature_degc);
  ++counters_.samples;
  const SensorSuiteConfig& c = sensors_->config();
  if (t_s >= next_mag_s_) {
    const RawMagCounts m = sensors_->mag(truth);
    mag.setCountsGain1(m.mx, m.my, m.mz);
    next_mag_s_ = t_s + 1.0 / c.mag.rate_hz;
  }
  if (t_s >= next_baro_s_) {
    const RawBaro b = sensors_->baro(truth);
    baro.setTrue(b.t_decidegc, b.p_pa);
    next_baro_s_ = t_s + 1.0 / c.baro.rate_hz;
  }
}

void SensorService::refuse(uint8_t seq, std::vector<uint8_t>& out) {
  emu::Response r;
  r.seq = seq;
  r.status = I2cResult::kBusError;
  r.n = 0;
  uint8_t frame[emu::kMaxFrame];
  const size_t len = emu::encodeResponse(r, frame, sizeof frame);
  out.insert(out.end(), frame, frame + len);
  ++counters_.refused;
}

void SensorService::handle(const emu::Request& req, double t_s, std::vector<uint8_t>& out) {
  // A read of the accelerometer's data registers starts a new sample of the flight.
  if (config_.simulate && req.op == emu::kOpRead && req.addr == accel.address() && req.reg == 0x32)
    simulate(t_s);
  bus_.now_us = static_cast<uint64_t>(t_s * 1e6);
  emu::Response r;
  r.seq = req.seq;
  if (req.op == emu::kOpWrite) {
    r.status = bus_.write(req.addr, req.reg, req.data, req.n);
    r.n = 0;
  } else {
    r.status = bus_.read(req.addr, req.reg, r.data, req.n);
    r.n = r.status == I2cResult::kOk ? req.n : 0;
  }
  if (r.status == I2cResult::kNack) ++counters_.nacked;
  uint8_t frame[emu::kMaxFrame];
  const size_t len = emu::encodeResponse(r, frame, sizeof frame);
  out.insert(out.end(), frame, frame + len);
  ++counters_.requests;
}

void SensorService::receive(const uint8_t* data, size_t n, double t_s, std::vector<uint8_t>& out) {
  for (size_t i = 0; i < n; ++i) {
    const uint32_t bad_before = parser_.counters().bad_crc + parser_.counters().bad_header;
    if (parser_.feed(data[i])) {
      handle(parser_.frame(), t_s, out);
    } else if (parser_.counters().bad_crc + parser_.counters().bad_header != bad_before &&
               parser_.lastRejectedSeq() >= 0) {
      refuse(static_cast<uint8_t>(parser_.lastRejectedSeq()), out);
    }
  }
}

bool SensorService::control(const std::string& line) {
  const bool silence = line.rfind("silence ", 0) == 0;
  const bool answer = line.rfind("answer ", 0) == 0;
  if (!silence && !answer) return false;
  const std::string chip = line.substr(line.find(' ') + 1);
  ChipModel* c = chip == "accel" ? static_cast<ChipModel*>(&accel)
                 : chip == "gyro" ? static_cast<ChipModel*>(&gyro)
                 : chip == "mag"  ? static_cast<ChipModel*>(&mag)
                 : chip == "baro" ? static_cast<ChipModel*>(&baro)
                                  : nullptr;
  if (!c) return false;
  c->present = answer;
  return true;
}

}  // namespace model
}  // namespace firmware
