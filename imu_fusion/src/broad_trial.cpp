#include "imu_fusion/orientation/broad_trial.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace imu_fusion {
namespace orientation {

bool loadBroadFlat(const std::string& path, BroadTrial* out, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    *error = "cannot open " + path;
    return false;
  }
  char magic[8];
  std::uint64_t n = 0;
  double rate = 0;
  bool ok = std::fread(magic, 1, 8, f) == 8 && std::memcmp(magic, "BRDFLAT1", 8) == 0 &&
            std::fread(&n, sizeof n, 1, f) == 1 && std::fread(&rate, sizeof rate, 1, f) == 1 && rate > 0 &&
            n < (1ull << 32);
  if (!ok) {
    std::fclose(f);
    *error = path + ": not a BRDFLAT1 file";
    return false;
  }
  std::vector<double> rows(static_cast<std::size_t>(n) * 14);
  ok = std::fread(rows.data(), sizeof(double), rows.size(), f) == rows.size();
  std::fclose(f);
  if (!ok) {
    *error = path + ": truncated";
    return false;
  }
  out->rate_hz = rate;
  out->n = n;
  out->gyr.resize(n * 3);
  out->acc.resize(n * 3);
  out->mag.resize(n * 3);
  out->quat.resize(n * 4);
  out->movement.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* r = &rows[i * 14];
    for (int k = 0; k < 3; ++k) {
      out->gyr[i * 3 + k] = r[k];
      out->acc[i * 3 + k] = r[3 + k];
      out->mag[i * 3 + k] = r[6 + k];
    }
    for (int k = 0; k < 4; ++k) out->quat[i * 4 + k] = r[9 + k];
    out->movement[i] = r[13] != 0.0 ? 1 : 0;
  }
  return true;
}

BroadScore scoreBroad(const std::vector<Quat<double>>& est, const BroadTrial& t) {
  double se_total = 0, se_heading = 0, se_incl = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < t.n && i < est.size(); ++i) {
    if (!t.movement[i]) continue;
    Quat<double> ref(t.quat[i * 4], t.quat[i * 4 + 1], t.quat[i * 4 + 2], t.quat[i * 4 + 3]);
    if (!ref.isFinite() || !est[i].isFinite()) continue;
    const Quat<double> e = (est[i].normalized() * ref.normalized().conjugate()).normalized();
    const double total = 2 * std::acos(std::fmin(1.0, std::fabs(e.w)));
    const double heading = 2 * std::atan(std::fabs(e.z / e.w));
    const double incl = 2 * std::acos(std::fmin(1.0, std::sqrt(e.w * e.w + e.z * e.z)));
    if (!std::isfinite(total) || !std::isfinite(heading) || !std::isfinite(incl)) continue;
    se_total += total * total;
    se_heading += heading * heading;
    se_incl += incl * incl;
    ++count;
  }
  BroadScore s;
  s.scored_samples = count;
  const double rad2deg = 180.0 / 3.14159265358979323846;
  if (count > 0) {
    s.total_rmse_deg = std::sqrt(se_total / count) * rad2deg;
    s.heading_rmse_deg = std::sqrt(se_heading / count) * rad2deg;
    s.inclination_rmse_deg = std::sqrt(se_incl / count) * rad2deg;
  } else {
    s.total_rmse_deg = s.heading_rmse_deg = s.inclination_rmse_deg = NAN;
  }
  return s;
}

std::vector<Quat<double>> runBroadTrial(OrientationFilter& filter, const BroadTrial& t, bool use_mag) {
  filter.reset();
  const double dt = 1.0 / t.rate_hz;
  std::vector<Quat<double>> out(t.n);
  for (std::size_t i = 0; i < t.n; ++i) {
    if (use_mag) filter.update(&t.gyr[i * 3], &t.acc[i * 3], &t.mag[i * 3], dt);
    else filter.update(&t.gyr[i * 3], &t.acc[i * 3], dt);
    out[i] = filter.quaternion();
  }
  return out;
}

}  // namespace orientation
}  // namespace imu_fusion
