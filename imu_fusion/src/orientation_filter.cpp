// Runtime selection of the portable filters by name (host side only).
#include "imu_fusion/orientation/orientation_filter.h"

#include <cstring>

#include "imu_fusion/orientation/complementary.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/kalman_angle.h"
#include "imu_fusion/orientation/madgwick.h"
#include "imu_fusion/orientation/mahony.h"

namespace imu_fusion {
namespace orientation {
namespace {

// Parameters are numbers or switches; by name both are doubles (a switch: > 0.5 on).
void assign(double& ref, double value) { ref = value; }
void assign(bool& ref, double value) { ref = value > 0.5; }
double asDouble(double v) { return v; }
double asDouble(bool v) { return v ? 1.0 : 0.0; }

template <class F>
class FilterAdapter final : public OrientationFilter {
 public:
  explicit FilterAdapter(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void reset() override { f_.reset(); }
  void update(const double* gyr, const double* acc, double dt) override { f_.update(gyr, acc, dt); }
  void updateMag(const double* mag) override { f_.updateMag(mag); }
  void update(const double* gyr, const double* acc, const double* mag, double dt) override {
    f_.update(gyr, acc, mag, dt);
  }
  void setForwardSpeed(double v) override { f_.setForwardSpeed(v); }
  Quat<double> quaternion() const override { return f_.quaternion(); }
  Vec3<double> gyroBias() const override { return f_.gyroBias(); }
  double tiltStd() const override { return f_.tiltStd(); }
  double headingStd() const override { return f_.headingStd(); }
  bool initialised() const override { return f_.initialised(); }

  bool setParam(const std::string& name, double value) override {
    typename F::Params p = f_.params();
    bool found = false;
    p.visit([&](const char* n, auto& ref, const char*) {
      if (name == n) { assign(ref, value); found = true; }
    });
    if (found) f_.setParams(p);
    return found;
  }
  bool getParam(const std::string& name, double* value) const override {
    typename F::Params p = f_.params();
    bool found = false;
    p.visit([&](const char* n, auto& ref, const char*) {
      if (name == n) { *value = asDouble(ref); found = true; }
    });
    return found;
  }
  std::vector<ParamInfo> params() const override {
    typename F::Params p = f_.params();
    std::vector<ParamInfo> out;
    p.visit([&](const char* n, auto& ref, const char* doc) { out.push_back({n, asDouble(ref), doc}); });
    return out;
  }

 private:
  std::string name_;
  F f_;
};

}  // namespace

std::vector<std::string> orientationFilterNames() {
  return {"decoupled", "mahony", "madgwick", "complementary", "kalman"};
}

std::unique_ptr<OrientationFilter> makeOrientationFilter(const std::string& name) {
  if (name == "decoupled" || name == "default") return std::make_unique<FilterAdapter<Decoupled<double>>>("decoupled");
  if (name == "mahony") return std::make_unique<FilterAdapter<Mahony<double>>>(name);
  if (name == "madgwick") return std::make_unique<FilterAdapter<Madgwick<double>>>(name);
  if (name == "complementary") return std::make_unique<FilterAdapter<Complementary<double>>>(name);
  if (name == "kalman") return std::make_unique<FilterAdapter<KalmanAngle<double>>>(name);
  return nullptr;
}

}  // namespace orientation
}  // namespace imu_fusion
