// The four chip models on one bus, and a clock that moves the models' time on.
#pragma once

#include "chip_models.h"
#include "firmware/clock.h"

namespace firmware {
namespace test {

// Every reading of the clock advances model time by step_us (a busy wait makes progress).
class ModelClock : public Clock {
 public:
  explicit ModelClock(model::ModelBus& bus, uint32_t step_us = 10) : bus_(bus), step_us_(step_us) {}
  uint32_t micros() override {
    bus_.now_us += step_us_;
    return static_cast<uint32_t>(bus_.now_us);
  }

 private:
  model::ModelBus& bus_;
  uint32_t step_us_;
};

struct Chips {
  model::Adxl345Model accel;
  model::Itg3200Model gyro;
  model::Hmc5883lModel mag;
  model::Bmp085Model baro;
  model::ModelBus bus{accel, gyro, mag, baro};
  ModelClock clock{bus};
};

}  // namespace test
}  // namespace firmware
