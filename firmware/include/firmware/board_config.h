// The firmware's parameters, one struct with its defaults (the build can override the
// FIRMWARE_* macros, firmware/README.md "Parameters"). PORTABLE.
#pragma once

#include <stdint.h>

#include "firmware/adxl345.h"
#include "firmware/bmp085.h"
#include "firmware/hmc5883l.h"
#include "firmware/itg3200.h"

#ifndef FIRMWARE_IMU_RATE_HZ
#define FIRMWARE_IMU_RATE_HZ 400
#endif
#ifndef FIRMWARE_FILTER_DECOUPLED
#define FIRMWARE_FILTER_DECOUPLED 0
#endif
#ifndef FIRMWARE_MAHONY_KP
#define FIRMWARE_MAHONY_KP 0.1f
#endif
#ifndef FIRMWARE_MAHONY_KI
#define FIRMWARE_MAHONY_KI 0.005f
#endif
#ifndef FIRMWARE_QUAT_EVERY
#define FIRMWARE_QUAT_EVERY 4
#endif

namespace firmware {

enum class FilterKind : uint8_t { kMahony = 0, kDecoupled = 1 };

struct BoardConfig {
  uint32_t imu_rate_hz = FIRMWARE_IMU_RATE_HZ;  // accelerometer + gyroscope sampling, D frames
  uint32_t gather_rate_hz = 100;                // G<n>: raw frames at this rate
  uint32_t mag_rate_hz = 75;                    // magnetometer polled at its output rate
  uint32_t status_period_us = 1000000;          // st at least this often (and on change)
  uint32_t reprobe_period_us = 1000000;         // a missing or failed sensor is probed again
  uint32_t quat_every = FIRMWARE_QUAT_EVERY;    // q1..q4 in every n-th streaming frame (0: never)
  FilterKind filter = FIRMWARE_FILTER_DECOUPLED ? FilterKind::kDecoupled : FilterKind::kMahony;
  float mahony_kp = FIRMWARE_MAHONY_KP;         // rad/s per rad
  float mahony_ki = FIRMWARE_MAHONY_KI;         // rad/s per rad s
  float declination_rad = 0.0f;                 // raw yaw (R3 z) from magnetic to true north
  float qnh_pa = 101325.0f;                     // altP: pressure altitude against this QNH
  bool stream_on_start = true;                  // stream without S1 (the board's button)
  bool checksum = true;                         // *HH after every frame
  Adxl345Config accel;
  Itg3200Config gyro;
  Hmc5883lConfig mag;
  Bmp085Config baro;
};

// Datasheet scales from counts to SI (the same as the driver's defaults, calibration.h).
constexpr float kAccelMps2PerCount = 0.0039f * 9.80665f;
constexpr float kGyroRadpsPerCount = (3.14159265358979f / 180.0f) / 14.375f;
constexpr float kMagTeslaPerCount = 1e-4f / 1090.0f;

}  // namespace firmware
