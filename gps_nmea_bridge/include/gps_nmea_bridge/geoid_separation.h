// Which geoid separation goes with a fix: the receiver's (GGA field 11), else the last
// one the receiver sent (it changes by well under a metre over kilometres, and keeping
// it stops gps/fix flipping between ellipsoid and MSL), else a geoid model's value at
// the fix, else none. ROS-free, so that the rule is unit-tested; the node publishes the
// result on gps/geoid_separation.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>

#include "gps_nmea_bridge/epoch_assembler.h"

namespace gps_nmea {

// Same numbers as imu_stack_msgs/GeoidSeparation's SOURCE_* constants.
enum class GeoidSource : uint8_t { kNone = 0, kReceiver = 1, kModel = 2 };
const char* to_string(GeoidSource s);

struct GeoidSeparation {
  std::optional<double> separation_m;  // empty with kNone
  GeoidSource source = GeoidSource::kNone;
};

class GeoidSeparationTracker {
 public:
  // Geoid height (m) at latitude, longitude (deg); empty where the model has none.
  using Model = std::function<std::optional<double>(double lat_deg, double lon_deg)>;
  explicit GeoidSeparationTracker(Model model = nullptr) : model_(std::move(model)) {}

  GeoidSeparation update(const Fix& fix);
  bool has_model() const { return static_cast<bool>(model_); }

 private:
  Model model_;
  std::optional<double> last_receiver_m_;
};

}  // namespace gps_nmea
