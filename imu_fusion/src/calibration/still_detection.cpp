// Moving-window standard deviation with prefix sums: O(n) whatever the window.
#include "imu_fusion/calibration/still_detection.h"

#include <algorithm>
#include <cmath>

namespace imu_fusion {
namespace calibration {

std::vector<bool> stillMask(const std::vector<double>& t_s, const std::vector<Eigen::Vector3d>& v,
                            double max_std, double window_s) {
  const std::size_t n = v.size();
  std::vector<bool> mask(n, false);
  if (t_s.size() != n || n == 0 || !(max_std > 0)) return mask;
  for (std::size_t i = 1; i < n; ++i)
    if (!(t_s[i] >= t_s[i - 1])) return mask;
  std::vector<Eigen::Vector3d> s(n + 1, Eigen::Vector3d::Zero()), s2(n + 1, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    s[i + 1] = s[i] + v[i];
    s2[i + 1] = s2[i] + v[i].cwiseProduct(v[i]);
  }
  const double half = 0.5 * window_s;
  std::size_t lo = 0, hi = 0;  // window [lo, hi)
  for (std::size_t i = 0; i < n; ++i) {
    while (t_s[lo] < t_s[i] - half) ++lo;
    if (hi < i + 1) hi = i + 1;
    while (hi < n && t_s[hi] <= t_s[i] + half) ++hi;
    const double m = static_cast<double>(hi - lo);
    if (m < 3) continue;  // too few samples to judge
    const Eigen::Vector3d mean = (s[hi] - s[lo]) / m;
    const Eigen::Vector3d var = ((s2[hi] - s2[lo]) / m - mean.cwiseProduct(mean)).cwiseMax(0.0);
    mask[i] = var.cwiseSqrt().maxCoeff() <= max_std;
  }
  return mask;
}

std::vector<StillSegment> findStillSegments(const std::vector<double>& t_s,
                                            const std::vector<Eigen::Vector3d>& v,
                                            const StillDetectionOptions& options) {
  std::vector<StillSegment> out;
  double max_std = options.max_std;
  if (!(max_std > 0)) {
    std::vector<double> norms;
    norms.reserve(v.size());
    for (const auto& x : v) norms.push_back(x.norm());
    if (norms.empty()) return out;
    std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
    max_std = options.max_relative_std * norms[norms.size() / 2];
  }
  const std::vector<bool> mask = stillMask(t_s, v, max_std, options.window_s);
  std::size_t i = 0;
  while (i < mask.size()) {
    if (!mask[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < mask.size() && mask[j]) ++j;
    if (t_s[j - 1] - t_s[i] >= options.min_duration_s) {
      StillSegment seg;
      seg.begin = i;
      seg.end = j;
      seg.t_begin_s = t_s[i];
      seg.t_end_s = t_s[j - 1];
      for (std::size_t k = i; k < j; ++k) seg.mean += v[k];
      seg.mean /= static_cast<double>(j - i);
      for (std::size_t k = i; k < j; ++k) seg.std += (v[k] - seg.mean).cwiseAbs2();
      seg.std = (seg.std / static_cast<double>(j - i)).cwiseSqrt();
      out.push_back(seg);
    }
    i = j;
  }
  return out;
}

}  // namespace calibration
}  // namespace imu_fusion
