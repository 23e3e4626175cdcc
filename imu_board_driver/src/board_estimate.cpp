// The board's cooked fields, checked group by group (board_estimate.h).
#include "imu_board_driver/board_estimate.h"

#include <charconv>
#include <cmath>

namespace imu_board {
namespace {

constexpr double kMradToRad = 1e-3;
constexpr double kDopScale = 1e-2;  // the protocol sends DOPs times 100

// How many of the fields are in the frame.
int presentCount(const DataFields& f, const FieldId* ids, int n) {
  int k = 0;
  for (int i = 0; i < n; ++i) k += f.has(ids[i]) ? 1 : 0;
  return k;
}

// Takes a group of n fields: absent (false, not counted), partial (counted), or all there.
bool takeGroup(const DataFields& f, const FieldId* ids, int n, double* out, EstimatePart part,
               EstimateDrops& drops) {
  const int k = presentCount(f, ids, n);
  if (k == 0) return false;
  if (k < n) {
    ++drops.at(part, EstimateDrop::kIncomplete);
    return false;
  }
  for (int i = 0; i < n; ++i) out[i] = f.get(ids[i]);
  return true;
}

bool withinAbs(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!(std::fabs(v[i]) <= bound)) return false;
  return true;
}

// Board world (X north, Y east, Z up, board-protocol.md section 5) to ENU.
void boardWorldToEnu(const double board[3], double enu[3]) {
  enu[0] = board[1];
  enu[1] = board[0];
  enu[2] = board[2];
}

// Euler angles in mrad: roll and yaw within +-pi, pitch within +-pi/2 (plus rounding).
bool takeEuler(const DataFields& f, const FieldId ids[3], EstimatePart part,
               const EstimateLimits& lim, double rad[3], EstimateDrops& drops) {
  double mrad[3];
  if (!takeGroup(f, ids, 3, mrad, part, drops)) return false;
  for (int i = 0; i < 3; ++i) rad[i] = mrad[i] * kMradToRad;
  const bool ok = std::fabs(rad[0]) <= M_PI + lim.angle_slack_rad &&
                  std::fabs(rad[1]) <= M_PI / 2 + lim.angle_slack_rad &&
                  std::fabs(rad[2]) <= M_PI + lim.angle_slack_rad;
  if (!ok) ++drops.at(part, EstimateDrop::kOutOfRange);
  return ok;
}

// A vector group in the board's world, bounded, turned into ENU.
bool takeWorldVector(const DataFields& f, const FieldId ids[3], EstimatePart part, double bound,
                     double enu[3], EstimateDrops& drops) {
  double board[3];
  if (!takeGroup(f, ids, 3, board, part, drops)) return false;
  if (!withinAbs(board, 3, bound)) {
    ++drops.at(part, EstimateDrop::kOutOfRange);
    return false;
  }
  boardWorldToEnu(board, enu);
  return true;
}

}  // namespace

const char* estimatePartName(EstimatePart part) {
  static const char* const kNames[kEstimatePartCount] = {
      "quaternion", "euler", "euler raw", "fix", "hdop", "baro altitude",
      "position", "velocity", "increment"};
  const int i = static_cast<int>(part);
  return (i >= 0 && i < kEstimatePartCount) ? kNames[i] : "?";
}

uint64_t EstimateDrops::total() const {
  uint64_t sum = 0;
  for (const auto& part : count)
    for (uint64_t c : part) sum += c;
  return sum;
}

void extractBoardEstimate(const DataFields& f, const EstimateLimits& lim, BoardEstimate& out,
                          EstimateDrops& drops) {
  out = BoardEstimate{};
  auto mark = [&out](EstimatePart p) { out.valid |= BoardEstimate::bit(p); };

  // Filtered quaternion: close enough to unit length, then normalised.
  static const FieldId kQ[4] = {FieldId::q1, FieldId::q2, FieldId::q3, FieldId::q4};
  double q[4];
  if (takeGroup(f, kQ, 4, q, EstimatePart::kQuaternion, drops)) {
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::fabs(norm - 1.0) <= lim.quaternion_norm_tol) {
      for (int i = 0; i < 4; ++i) out.q_wxyz[i] = q[i] / norm;
      mark(EstimatePart::kQuaternion);
    } else {
      ++drops.at(EstimatePart::kQuaternion, EstimateDrop::kOutOfRange);
    }
  }

  // Euler angles, filtered and raw (mrad).
  static const FieldId kEulerIds[3] = {FieldId::x_c, FieldId::y_c, FieldId::z_c};
  static const FieldId kRawIds[3] = {FieldId::x, FieldId::y, FieldId::z};
  if (takeEuler(f, kEulerIds, EstimatePart::kEuler, lim, out.euler_rad, drops)) mark(EstimatePart::kEuler);
  if (takeEuler(f, kRawIds, EstimatePart::kEulerRaw, lim, out.euler_raw_rad, drops))
    mark(EstimatePart::kEulerRaw);

  // GPS position: latitude, longitude, altitude above MSL; (0, 0) is a board without a fix.
  static const FieldId kFixIds[3] = {FieldId::latG, FieldId::lonG, FieldId::altG};
  double fix[3];
  if (takeGroup(f, kFixIds, 3, fix, EstimatePart::kFix, drops)) {
    const bool ok = std::fabs(fix[0]) <= 90.0 && std::fabs(fix[1]) <= 180.0 &&
                    !(fix[0] == 0.0 && fix[1] == 0.0) && fix[2] >= lim.altitude_min_m &&
                    fix[2] <= lim.altitude_max_m;
    if (ok) {
      out.lat_deg = fix[0];
      out.lon_deg = fix[1];
      out.alt_msl_m = fix[2];
      mark(EstimatePart::kFix);
    } else {
      ++drops.at(EstimatePart::kFix, EstimateDrop::kOutOfRange);
    }
  }

  // HDOP, sent times 100; zero or negative is no DOP at all.
  if (f.has(FieldId::hdop)) {
    const double hdop = f.get(FieldId::hdop) * kDopScale;
    if (hdop > 0.0 && hdop <= lim.hdop_max) {
      out.hdop = hdop;
      mark(EstimatePart::kHdop);
    } else {
      ++drops.at(EstimatePart::kHdop, EstimateDrop::kOutOfRange);
    }
  }

  // Barometric altitude.
  if (f.has(FieldId::altP)) {
    const double alt = f.get(FieldId::altP);
    if (alt >= lim.altitude_min_m && alt <= lim.altitude_max_m) {
      out.baro_altitude_m = alt;
      mark(EstimatePart::kBaroAltitude);
    } else {
      ++drops.at(EstimatePart::kBaroAltitude, EstimateDrop::kOutOfRange);
    }
  }

  // Inertial position, velocity and increments in the board's world.
  static const FieldId kP[3] = {FieldId::px, FieldId::py, FieldId::pz};
  static const FieldId kV[3] = {FieldId::vx, FieldId::vy, FieldId::vz};
  static const FieldId kD[3] = {FieldId::dx, FieldId::dy, FieldId::dz};
  if (takeWorldVector(f, kP, EstimatePart::kPosition, lim.position_max_m, out.position_enu_m, drops))
    mark(EstimatePart::kPosition);
  if (takeWorldVector(f, kV, EstimatePart::kVelocity, lim.velocity_max_mps, out.velocity_enu_mps, drops))
    mark(EstimatePart::kVelocity);
  if (takeWorldVector(f, kD, EstimatePart::kIncrement, lim.increment_max_m, out.increment_enu_m, drops))
    mark(EstimatePart::kIncrement);
}

void quaternionFromEuler(const double rpy[3], double q[4]) {
  // q = qz(yaw) qy(pitch) qx(roll), written out for the half angles.
  const double cr = std::cos(rpy[0] / 2), sr = std::sin(rpy[0] / 2);
  const double cp = std::cos(rpy[1] / 2), sp = std::sin(rpy[1] / 2);
  const double cy = std::cos(rpy[2] / 2), sy = std::sin(rpy[2] / 2);
  q[0] = cy * cp * cr + sy * sp * sr;
  q[1] = cy * cp * sr - sy * sp * cr;
  q[2] = cy * sp * cr + sy * cp * sr;
  q[3] = sy * cp * cr - cy * sp * sr;
}

void eulerFromQuaternion(const double q[4], double rpy[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  rpy[0] = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  const double s = 2 * (w * y - z * x);
  rpy[1] = std::asin(s > 1 ? 1 : (s < -1 ? -1 : s));  // clamp rounding past the poles
  rpy[2] = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

void covarianceFromHdop(double hdop, double uere_m, double covariance[9]) {
  const double horizontal = hdop * uere_m;
  for (int i = 0; i < 9; ++i) covariance[i] = 0.0;
  covariance[0] = covariance[4] = horizontal * horizontal / 2.0;
  covariance[8] = 4.0 * horizontal * horizontal;
}

bool ggaGeoidSeparation(std::string_view s, double& separation_m) {
  // "$ttGGA," then fields; the separation is the 11th field after the sentence name.
  if (s.size() < 7 || s[0] != '$' || s.substr(3, 4) != "GGA,") return false;
  size_t start = 7;
  for (int field = 1; field < 11; ++field) {
    const size_t comma = s.find(',', start);
    if (comma == std::string_view::npos) return false;
    start = comma + 1;
  }
  size_t end = start;
  while (end < s.size() && s[end] != ',' && s[end] != '*') ++end;
  if (end == start) return false;
  const char* first = s.data() + start;
  const char* last = s.data() + end;
  bool negative = false;
  if (*first == '-' || *first == '+') {
    negative = *first == '-';
    ++first;
  }
  double v = 0;
  const auto r = std::from_chars(first, last, v, std::chars_format::fixed);
  if (r.ec != std::errc() || r.ptr != last || !std::isfinite(v)) return false;
  separation_m = negative ? -v : v;
  return true;
}

}  // namespace imu_board
