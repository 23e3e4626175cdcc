#include "imu_board_driver/sensor_watch.h"

namespace imu_board {

const char* toString(SensorHealth health) {
  switch (health) {
    case SensorHealth::kNotSeen: return "no readings yet";
    case SensorHealth::kOk: return "ok";
    case SensorHealth::kWarn: return "silent";
    case SensorHealth::kError: return "silent for long";
  }
  return "?";
}

bool BoardStatus::parse(const char* text, std::size_t len) {
  if (len != kBoardElements) return false;
  for (std::size_t i = 0; i < len; ++i) {
    const char c = text[i];
    if (!((c >= '0' && c <= '9') || c == 'A' || c == 'B')) return false;
  }
  for (std::size_t i = 0; i < len; ++i) code[i] = text[i];
  return true;
}

bool BoardStatus::parsePayload(std::string_view payload) {
  std::size_t at = 0;
  while (at < payload.size()) {
    std::size_t end = payload.find(',', at);
    if (end == std::string_view::npos) end = payload.size();
    const std::string_view pair = payload.substr(at, end - at);
    if (pair.size() > 3 && pair.substr(0, 3) == "st:") return parse(pair.data() + 3, pair.size() - 3);
    at = end + 1;
  }
  return false;
}

const char* BoardStatus::describe(char code) {
  switch (code) {
    case 0: return "not reported";
    case '0': return "not initialised";
    case '1': return "configured";
    case '2': return "connected";
    case '5': return "working";
    case 'A': return "error";
    case 'B': return "not found";
    default: return "unknown state";
  }
}

SensorHealth SensorWatch::health(double now_s) const {
  if (!ever_) return SensorHealth::kNotSeen;
  const double silent = now_s - last_s_;
  if (silent > error_after_s_) return SensorHealth::kError;
  if (silent > warn_after_s_) return SensorHealth::kWarn;
  return SensorHealth::kOk;
}

}  // namespace imu_board
