// The firmware's application, one step per IMU sample: read the sensors, run the
// on-board filters (Mahony or the default filter `decoupled`, and the altitude blend
// of the portable cores), speak the protocol (board-protocol.md: D frames with ts and
// n, R1/R2/R3, G<n>, S0/S1, E and L frames, the st status). PORTABLE: it sees the
// hardware only through I2cBus, Clock and FrameSink, so the host tests run it against
// the chips' register models, and the image runs it on I2C1 or the emulation link.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "baro_altitude/altitude_estimator.h"
#include "firmware/adxl345.h"
#include "firmware/bmp085.h"
#include "firmware/board_config.h"
#include "firmware/clock.h"
#include "firmware/command_reader.h"
#include "firmware/hmc5883l.h"
#include "firmware/i2c_bus.h"
#include "firmware/itg3200.h"
#include "imu_board_driver/frame_encoder.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/mahony.h"

namespace firmware {

class FrameSink {
 public:
  virtual void write(const char* data, size_t n) { (void)data, (void)n; }

 protected:
  ~FrameSink() = default;
};

struct BoardCounters {
  uint32_t steps = 0;
  uint32_t data_frames = 0;
  uint32_t error_frames = 0;
  uint32_t imu_read_failures = 0;
  uint32_t mag_readings = 0;
  uint32_t baro_readings = 0;
  uint32_t encode_failures = 0;
};

// Sensor order of the st field (thesis table 12).
enum SensorIndex : uint8_t { kAccel = 0, kMag = 1, kGyro = 2, kBaro = 3, kSensorCount = 4 };

class BoardLoop {
 public:
  BoardLoop(I2cBus& bus, Clock& clock, FrameSink& out, const BoardConfig& config = BoardConfig());

  // Probes and configures the four sensors, announces the firmware (L frame).
  void start(uint32_t now_us);
  // One IMU sample period at now_us (the sample's ts).
  void step(uint32_t now_us);
  // A byte received from the host.
  void receive(char byte, uint32_t now_us);
  // An L (log) or E (error) frame with text.
  void sendText(char code, const char* text, size_t len);

  bool streaming() const { return streaming_; }
  uint32_t gatherLeft() const { return gather_left_; }
  // "555500": the four sensors, GPS, SD card (thesis table 12).
  const char* status() const { return status_; }
  SensorState sensorState(SensorIndex i) const;
  const BoardCounters& counters() const { return counters_; }
  const CommandReader& commands() const { return reader_; }
  // The selected filter's orientation (sensor to ENU), w x y z.
  void quaternion(float q[4]) const;

 private:
  void probe(SensorIndex i, uint32_t now_us);
  void readSensors(uint32_t now_us);
  void runFilters(uint32_t now_us);
  void handleCommand(const BoardCommand& c);
  void updateStatus();
  void reportState(SensorIndex i, SensorState before, uint32_t now_us);
  void addRaw(imu_board::DataFrameWriter& w, uint32_t ts, bool all);
  bool statusDue(uint32_t now_us) const;
  void answerRequest(int kind, uint32_t ts);
  void send(const imu_board::DataFrameWriter& w, bool with_status, uint32_t now_us);
  int64_t extendUs(uint32_t now_us);

  I2cBus& bus_;
  Clock& clock_;
  FrameSink& out_;
  BoardConfig config_;
  float dt_s_;

  Adxl345 accel_;
  Itg3200 gyro_;
  Hmc5883l mag_;
  Bmp085 baro_;
  uint32_t next_probe_us_[kSensorCount] = {0, 0, 0, 0};
  uint32_t next_mag_us_ = 0;
  uint32_t mag_period_us_;

  imu_fusion::orientation::Mahony<float> mahony_;
  imu_fusion::orientation::Decoupled<float> decoupled_;
  baro_altitude::AltitudeEstimator<float> altitude_;

  // Latest readings.
  int16_t acc_[3] = {0, 0, 0};
  Itg3200Sample gyr_{};
  int16_t magc_[3] = {0, 0, 0};
  int32_t temp_dc_ = 0, pressure_pa_ = 0;
  bool imu_ok_ = false, have_mag_ = false, mag_new_ = false, have_baro_ = false, baro_new_ = false;
  float alt_m_ = 0.0f;
  bool have_alt_ = false;

  CommandReader reader_;
  int pending_requests_[4] = {0, 0, 0, 0};
  int n_requests_ = 0;
  bool streaming_;
  uint32_t gather_left_ = 0;
  uint32_t gather_every_ = 4, gather_phase_ = 0;
  uint16_t n_ = 0;
  uint32_t stream_count_ = 0;

  char status_[7] = {'0', '0', '0', '0', '0', '0', '\0'};
  bool status_changed_ = true;
  uint32_t last_status_us_ = 0;
  uint32_t last_now_us_ = 0;
  int64_t time_us_ = 0;
  bool have_time_ = false;
  BoardCounters counters_;
};

}  // namespace firmware
