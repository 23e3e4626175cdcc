#include "firmware/board_loop.h"

#include <math.h>

namespace firmware {
namespace {

const char* const kSensorName[kSensorCount] = {"ADXL345", "HMC5883L", "ITG-3200", "BMP085"};

size_t copyText(char* out, size_t pos, size_t cap, const char* text) {
  while (*text && pos + 1 < cap) out[pos++] = *text++;
  out[pos] = '\0';
  return pos;
}

bool usable(SensorState s) { return s == SensorState::kConfigured || s == SensorState::kWorking; }

baro_altitude::AltitudeEstimatorConfig<float> altitudeConfig(float qnh_pa) {
  // Barometer only on the board (no GPS fix reaches the filter here): altitude against QNH.
  baro_altitude::AltitudeEstimatorConfig<float> c;
  c.reference.mode = baro_altitude::ReferenceMode::kQnh;
  c.reference.qnh_pa = qnh_pa;
  return c;
}

imu_fusion::orientation::MahonyParams<float> mahonyParams(const BoardConfig& c) {
  imu_fusion::orientation::MahonyParams<float> p;
  p.kp = c.mahony_kp;
  p.ki = c.mahony_ki;
  return p;
}

}  // namespace

BoardLoop::BoardLoop(I2cBus& bus, Clock& clock, FrameSink& out, const BoardConfig& config)
    : bus_(bus),
      clock_(clock),
      out_(out),
      config_(config),
      dt_s_(1.0f / static_cast<float>(config.imu_rate_hz)),
      mag_period_us_(1000000u / (2 * (config.mag_rate_hz ? config.mag_rate_hz : 1))),
      mahony_(mahonyParams(config)),
      altitude_(altitudeConfig(config.qnh_pa)),
      streaming_(config.stream_on_start) {
  const uint32_t g = config.gather_rate_hz ? config.gather_rate_hz : 1;
  gather_every_ = config.imu_rate_hz / g ? config.imu_rate_hz / g : 1;
}

SensorState BoardLoop::sensorState(SensorIndex i) const {
  switch (i) {
    case kAccel: return accel_.state();
    case kMag: return mag_.state();
    case kGyro: return gyro_.state();
    case kBaro: return baro_.state();
    default: return SensorState::kNotInitialised;
  }
}

void BoardLoop::quaternion(float q[4]) const {
  const auto v = config_.filter == FilterKind::kMahony ? mahony_.quaternion() : decoupled_.quaternion();
  q[0] = v.w;
  q[1] = v.x;
  q[2] = v.y;
  q[3] = v.z;
}

void BoardLoop::start(uint32_t now_us) {
  // Every sensor once, in the status order; a failure is reported and retried later.
  for (int i = 0; i < kSensorCount; ++i) probe(static_cast<SensorIndex>(i), now_us);
  imu_board::DataFrameWriter w;
  w.addInt("firmware_rate_hz", config_.imu_rate_hz);
  w.addInt("filter_decoupled", config_.filter == FilterKind::kDecoupled ? 1 : 0);
  w.addInt("streaming", streaming_ ? 1 : 0);
  sendText('L', w.payload(), w.size());
}

void BoardLoop::probe(SensorIndex i, uint32_t now_us) {
  // (Re)initialise one sensor; E frame when it turns not found / error.
  const SensorState before = sensorState(i);
  switch (i) {
    case kAccel: accel_.init(bus_, config_.accel); break;
    case kMag: mag_.init(bus_, clock_, config_.mag); break;
    case kGyro: gyro_.init(bus_, config_.gyro); break;
    case kBaro: baro_.init(bus_, config_.baro); break;
    default: break;
  }
  next_probe_us_[i] = now_us + config_.reprobe_period_us;
  if (i == kMag) next_mag_us_ = now_us;
  reportState(i, before, now_us);
}

void BoardLoop::reportState(SensorIndex i, SensorState before, uint32_t now_us) {
  // An E frame when a sensor becomes absent or fails; an L frame when it recovers.
  const SensorState now = sensorState(i);
  updateStatus();
  if (now == before) return;
  char text[64];
  size_t len = copyText(text, 0, sizeof text, kSensorName[i]);
  const bool lost = now == SensorState::kNotFound || now == SensorState::kError;
  if (lost) {
    len = copyText(text, len, sizeof text, now == SensorState::kNotFound ? " not found" : " error");
    next_probe_us_[i] = now_us + config_.reprobe_period_us;  // probed again a period later
    ++counters_.error_frames;
    sendText('E', text, len);
  } else if (before == SensorState::kNotFound || before == SensorState::kError) {
    len = copyText(text, len, sizeof text, " working again");
    sendText('L', text, len);
  }
}

void BoardLoop::updateStatus() {
  // st: accelerometer, magnetometer, gyroscope, barometer, GPS (none here), SD card.
  for (int i = 0; i < kSensorCount; ++i) {
    const char c = static_cast<char>(sensorState(static_cast<SensorIndex>(i)));
    if (status_[i] != c) {
      status_[i] = c;
      status_changed_ = true;
    }
  }
}

int64_t BoardLoop::extendUs(uint32_t now_us) {
  // 64-bit microseconds from the wrapping 32-bit clock (the altitude core's stamps).
  if (!have_time_) {
    time_us_ = now_us;
    have_time_ = true;
  } else {
    time_us_ += static_cast<uint32_t>(now_us - last_now_us_);
  }
  last_now_us_ = now_us;
  return time_us_;
}

void BoardLoop::readSensors(uint32_t now_us) {
  // Accelerometer and gyroscope every sample: both or the sample is incomplete.
  const SensorState a0 = accel_.state(), g0 = gyro_.state(), m0 = mag_.state(), b0 = baro_.state();
  const bool acc_ok = usable(a0) && accel_.read(bus_, acc_);
  const bool gyr_ok = usable(g0) && gyro_.read(bus_, gyr_);
  imu_ok_ = acc_ok && gyr_ok;
  if (!imu_ok_) ++counters_.imu_read_failures;

  // Magnetometer's data-ready at twice its output rate, so that no measurement is missed.
  if (usable(m0) && elapsedUs(now_us, next_mag_us_) >= 0) {
    next_mag_us_ += mag_period_us_;
    if (elapsedUs(now_us, next_mag_us_) > 0) next_mag_us_ = now_us + mag_period_us_;
    int16_t m[3];
    if (mag_.poll(bus_, m) == 1) {
      for (int i = 0; i < 3; ++i) magc_[i] = m[i];
      have_mag_ = mag_new_ = true;
      ++counters_.mag_readings;
    }
  }

  // Barometer: its conversions advance without blocking.
  if (usable(b0)) {
    int32_t t = 0, p = 0;
    if (baro_.poll(bus_, now_us, t, p) == 1) {
      temp_dc_ = t;
      pressure_pa_ = p;
      have_baro_ = baro_new_ = true;
      ++counters_.baro_readings;
    }
  }
  reportState(kAccel, a0, now_us);
  reportState(kGyro, g0, now_us);
  reportState(kMag, m0, now_us);
  reportState(kBaro, b0, now_us);
}

void BoardLoop::runFilters(uint32_t now_us) {
  // Orientation: the gyro/accelerometer step, then the magnetometer when it is new.
  if (imu_ok_) {
    float gyr[3], acc[3];
    for (int i = 0; i < 3; ++i) {
      gyr[i] = kGyroRadpsPerCount * static_cast<float>(gyr_.rate[i]);
      acc[i] = kAccelMps2PerCount * static_cast<float>(acc_[i]);
    }
    float mag[3];
    for (int i = 0; i < 3; ++i) mag[i] = kMagTeslaPerCount * static_cast<float>(magc_[i]);
    if (config_.filter == FilterKind::kMahony) {
      mahony_.update(gyr, acc, dt_s_);
      if (mag_new_) mahony_.updateMag(mag);
    } else {
      decoupled_.update(gyr, acc, dt_s_);
      if (mag_new_) decoupled_.updateMag(mag);
    }
  }
  // Altitude: each new barometer reading into the blend.
  const int64_t t_us = extendUs(now_us);
  if (baro_new_) {
    altitude_.addTemperature(t_us, 0.1f * static_cast<float>(temp_dc_));
    altitude_.addPressure(t_us, static_cast<float>(pressure_pa_));
    const auto s = altitude_.solution();
    if (s.valid) {
      alt_m_ = s.altitude_msl_m;
      have_alt_ = true;
    }
  }
}

void BoardLoop::step(uint32_t now_us) {
  ++counters_.steps;
  // A command frame that ended with a quiet line.
  const CommandReader::Event e = reader_.poll(now_us);
  if (e == CommandReader::Event::kCommand) handleCommand(reader_.command());
  if (e == CommandReader::Event::kError) sendText('E', describeCommandError(reader_.error()), 0);

  // One missing or failed sensor probed again per step, when its time has come.
  for (int i = 0; i < kSensorCount; ++i) {
    const SensorIndex s = static_cast<SensorIndex>(i);
    if (!usable(sensorState(s)) && elapsedUs(now_us, next_probe_us_[i]) >= 0) {
      probe(s, now_us);
      break;
    }
  }

  readSensors(now_us);
  runFilters(now_us);

  // Frames of this sample: gather, stream, then the requests.
  imu_board::DataFrameWriter w;
  if (gather_left_ > 0) {
    if (gather_phase_++ % gather_every_ == 0) {
      addRaw(w, now_us, false);
      send(w, statusDue(now_us), now_us);
      if (--gather_left_ == 0) sendText('L', "gather done", 0);
    }
  } else if (streaming_) {
    addRaw(w, now_us, false);
    const uint32_t k = stream_count_++;
    if (config_.quat_every > 0 && k % config_.quat_every == 0) {
      float q[4];
      quaternion(q);
      w.addFloat("q1", q[0], 6);
      w.addFloat("q2", q[1], 6);
      w.addFloat("q3", q[2], 6);
      w.addFloat("q4", q[3], 6);
    }
    send(w, statusDue(now_us), now_us);
  }
  for (int i = 0; i < n_requests_; ++i) answerRequest(pending_requests_[i], now_us);
  n_requests_ = 0;
  mag_new_ = false;
}

void BoardLoop::addRaw(imu_board::DataFrameWriter& w, uint32_t ts, bool all) {
  // ts, n, the IMU, and the slower sensors when new (or all: R1).
  w.clear();
  w.addInt("ts", ts);
  w.addInt("n", ++n_);
  if (imu_ok_) {
    w.addInt("ax", acc_[0]);
    w.addInt("ay", acc_[1]);
    w.addInt("az", acc_[2]);
    w.addInt("gx", gyr_.rate[0]);
    w.addInt("gy", gyr_.rate[1]);
    w.addInt("gz", gyr_.rate[2]);
  }
  if (have_mag_ && (mag_new_ || all)) {
    w.addInt("mx", magc_[0]);
    w.addInt("my", magc_[1]);
    w.addInt("mz", magc_[2]);
  }
  if (have_baro_ && (baro_new_ || all)) {
    w.addInt("p", pressure_pa_);
    w.addInt("t", temp_dc_);
    if (!all) baro_new_ = false;
  }
}

bool BoardLoop::statusDue(uint32_t now_us) const {
  return status_changed_ || now_us - last_status_us_ >= config_.status_period_us;
}

void BoardLoop::send(const imu_board::DataFrameWriter& w, bool with_status, uint32_t now_us) {
  // The pairs, then (when asked) st: six characters, which the numeric writer cannot add.
  char payload[imu_board::DataFrameWriter::kCapacity + 1];
  size_t len = 0;
  for (; len < w.size(); ++len) payload[len] = w.payload()[len];
  if (with_status && len + 10 <= imu_board::DataFrameWriter::kCapacity) {
    const char* name = "st:";
    for (int i = 0; i < 3; ++i) payload[len++] = name[i];
    for (int i = 0; i < 6; ++i) payload[len++] = status_[i];
    payload[len++] = ',';
    status_changed_ = false;
    last_status_us_ = now_us;
  }
  char frame[300];
  const size_t n = w.ok() ? imu_board::encodeFrame(frame, sizeof frame, 'P', 'C', 'D', payload, len,
                                                   config_.checksum, true)
                          : 0;
  if (n == 0) {
    ++counters_.encode_failures;
    return;
  }
  out_.write(frame, n);
  ++counters_.data_frames;
}

void BoardLoop::answerRequest(int kind, uint32_t ts) {
  // R1 raw (every field), R2 quaternion + altitude, R3 Euler angles in mrad + altitude.
  imu_board::DataFrameWriter w;
  if (kind == 1) {
    addRaw(w, ts, true);
    send(w, true, ts);
    return;
  }
  w.addInt("ts", ts);
  w.addInt("n", ++n_);
  float q[4];
  quaternion(q);
  if (kind == 2) {
    w.addFloat("q1", q[0], 6);
    w.addFloat("q2", q[1], 6);
    w.addFloat("q3", q[2], 6);
    w.addFloat("q4", q[3], 6);
  } else {
    // Raw angles: roll and pitch from the accelerometer, yaw from the levelled
    // magnetometer (ENU: 0 = x towards east); filtered: the quaternion's roll/pitch/yaw.
    const float ax = static_cast<float>(acc_[0]), ay = static_cast<float>(acc_[1]), az = static_cast<float>(acc_[2]);
    const float roll = atan2f(ay, az);
    const float pitch = atan2f(-ax, sqrtf(ay * ay + az * az));
    const float mx = static_cast<float>(magc_[0]), my = static_cast<float>(magc_[1]), mz = static_cast<float>(magc_[2]);
    const float cr = cosf(roll), sr = sinf(roll), cp = cosf(pitch), sp = sinf(pitch);
    const float my_l = my * cr - mz * sr;                        // Rx(roll) m, y
    const float mz_r = my * sr + mz * cr;                        // Rx(roll) m, z
    const float mx_l = mx * cp + mz_r * sp;                      // Ry(pitch), x
    float yaw = atan2f(mx_l, my_l) - config_.declination_rad;
    yaw = atan2f(sinf(yaw), cosf(yaw));
    const float w0 = q[0], x0 = q[1], y0 = q[2], z0 = q[3];
    const float roll_c = atan2f(2.0f * (w0 * x0 + y0 * z0), 1.0f - 2.0f * (x0 * x0 + y0 * y0));
    float s = 2.0f * (w0 * y0 - z0 * x0);
    s = s > 1.0f ? 1.0f : (s < -1.0f ? -1.0f : s);
    const float pitch_c = asinf(s);
    const float yaw_c = atan2f(2.0f * (w0 * z0 + x0 * y0), 1.0f - 2.0f * (y0 * y0 + z0 * z0));
    w.addInt("x", static_cast<int64_t>(lroundf(roll * 1000.0f)));
    w.addInt("y", static_cast<int64_t>(lroundf(pitch * 1000.0f)));
    w.addInt("z", static_cast<int64_t>(lroundf(yaw * 1000.0f)));
    w.addInt("x_c", static_cast<int64_t>(lroundf(roll_c * 1000.0f)));
    w.addInt("y_c", static_cast<int64_t>(lroundf(pitch_c * 1000.0f)));
    w.addInt("z_c", static_cast<int64_t>(lroundf(yaw_c * 1000.0f)));
  }
  if (have_alt_) w.addFloat("altP", alt_m_, 2);
  send(w, false, ts);
}

void BoardLoop::receive(char byte, uint32_t now_us) {
  const CommandReader::Event e = reader_.feed(byte, now_us);
  if (e == CommandReader::Event::kCommand) handleCommand(reader_.command());
  if (e == CommandReader::Event::kError) {
    ++counters_.error_frames;
    sendText('E', describeCommandError(reader_.error()), 0);
  }
}

void BoardLoop::handleCommand(const BoardCommand& c) {
  // S starts/stops streaming, G gathers, R is answered at the next sample.
  switch (c.code) {
    case 'S':
      streaming_ = c.arg == 1;
      sendText('L', streaming_ ? "streaming started" : "streaming stopped", 0);
      break;
    case 'G':
      gather_left_ = c.arg;
      gather_phase_ = 0;
      sendText('L', "gather started", 0);
      break;
    case 'R':
      if (n_requests_ < 4) pending_requests_[n_requests_++] = static_cast<int>(c.arg);
      break;
    default: break;
  }
}

void BoardLoop::sendText(char code, const char* text, size_t len) {
  if (len == 0)
    while (text[len]) ++len;
  char frame[300];
  const size_t n = imu_board::encodeFrame(frame, sizeof frame, 'P', 'C', code, text, len, config_.checksum, true);
  if (n == 0) {
    ++counters_.encode_failures;
    return;
  }
  out_.write(frame, n);
}

}  // namespace firmware
