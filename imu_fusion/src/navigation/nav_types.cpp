#include "imu_fusion/navigation/nav_types.h"

namespace imu_fusion {
namespace navigation {

const char* toString(InputResult r) {
  switch (r) {
    case InputResult::kAccepted: return "accepted";
    case InputResult::kUsedForInit: return "used for initialisation";
    case InputResult::kWaitingForInit: return "waiting for initialisation";
    case InputResult::kRejectedNotFinite: return "rejected: NaN/Inf";
    case InputResult::kRejectedOutOfOrder: return "rejected: stamp not increasing";
    case InputResult::kRejectedStale: return "rejected: stamp too far from filter time";
    case InputResult::kRejectedNoFix: return "rejected: no GPS fix";
    case InputResult::kRejectedGate: return "rejected: outside chi-square gate";
    case InputResult::kRejectedDisturbed: return "rejected: magnetic field disturbed";
    case InputResult::kRejectedLowSpeed: return "rejected: too slow for course";
    case InputResult::kRejectedBadCovariance: return "rejected: invalid covariance";
    case InputResult::kRejectedNumerical: return "rejected: numerical failure";
    case InputResult::kRejectedDisabled: return "ignored: aid disabled";
    case InputResult::kGapBridged: return "IMU gap bridged";
    case InputResult::kResetTimeJumpBack: return "reset: time jumped backwards";
    case InputResult::kResetGpsReacquired: return "GPS re-acquired: position re-seeded";
    case InputResult::kDecimated: return "skipped (rate limit)";
    case InputResult::kRejectedImplausible: return "rejected: accelerometer clipped or all zero";
    case InputResult::kResetBaroReacquired: return "baro re-acquired: offset re-seeded after a run of gated samples";
  }
  return "unknown";
}

const char* toString(Sensor s) {
  switch (s) {
    case Sensor::kImu: return "imu";
    case Sensor::kGpsFix: return "gps_fix";
    case Sensor::kGpsVelocity: return "gps_velocity";
    case Sensor::kGpsCourse: return "gps_course";
    case Sensor::kBaro: return "baro";
    case Sensor::kMag: return "mag";
    case Sensor::kOrientation: return "orientation";
  }
  return "unknown";
}

const char* toString(NavPhase p) {
  switch (p) {
    case NavPhase::kWaitingForAttitude: return "waiting for attitude";
    case NavPhase::kWaitingForGps: return "waiting for GPS";
    case NavPhase::kRunning: return "running";
  }
  return "unknown";
}

std::uint64_t InputCounters::rejected(Sensor s) const {
  std::uint64_t total = 0;
  for (int r = 0; r < kInputResultCount; ++r) {
    const InputResult res = static_cast<InputResult>(r);
    switch (res) {
      case InputResult::kRejectedNotFinite:
      case InputResult::kRejectedOutOfOrder:
      case InputResult::kRejectedStale:
      case InputResult::kRejectedNoFix:
      case InputResult::kRejectedGate:
      case InputResult::kRejectedDisturbed:
      case InputResult::kRejectedBadCovariance:
      case InputResult::kRejectedNumerical:
      case InputResult::kRejectedImplausible:
        total += get(s, res);
        break;
      default:
        break;
    }
  }
  return total;
}

}  // namespace navigation
}  // namespace imu_fusion
