// Host-side (not MCU) runtime-polymorphic face of the portable orientation filters: the
// AHRS node and broad_eval pick a filter by name and set any parameter by name.
// The portable filters themselves stay template classes without virtual functions.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "imu_fusion/orientation/quaternion.h"

namespace imu_fusion {
namespace orientation {

struct ParamInfo {
  std::string name;
  double value;  // current value
  std::string doc;
};

class OrientationFilter {
 public:
  virtual ~OrientationFilter() = default;
  virtual std::string name() const = 0;
  virtual void reset() = 0;
  // rad/s, m/s^2, dt in s. Inputs may be NaN/Inf: such samples are skipped.
  virtual void update(const double* gyr, const double* acc, double dt) = 0;
  // Any unit (only the direction and relative norm matter).
  virtual void updateMag(const double* mag) = 0;
  // Gyro + accelerometer + magnetometer of one instant (the thesis's combined step).
  virtual void update(const double* gyr, const double* acc, const double* mag, double dt) = 0;
  // Measured forward speed along the sensor x axis, m/s (coordinated-turn compensation).
  virtual void setForwardSpeed(double speed_mps) = 0;
  // Sensor-to-ENU orientation.
  virtual Quat<double> quaternion() const = 0;
  virtual Vec3<double> gyroBias() const = 0;
  virtual double tiltStd() const = 0;     // rad
  virtual double headingStd() const = 0;  // rad
  virtual bool initialised() const = 0;
  // false when the filter has no such parameter.
  virtual bool setParam(const std::string& name, double value) = 0;
  virtual bool getParam(const std::string& name, double* value) const = 0;
  virtual std::vector<ParamInfo> params() const = 0;
};

// Names: "decoupled" (the default), "mahony", "madgwick", "complementary", "kalman".
// Returns nullptr for an unknown name.
std::unique_ptr<OrientationFilter> makeOrientationFilter(const std::string& name);
std::vector<std::string> orientationFilterNames();
inline const char* defaultOrientationFilterName() { return "decoupled"; }

}  // namespace orientation
}  // namespace imu_fusion
