// broad_eval_core: the C++ half of scripts/broad_eval. Runs one filter of the portable
// core over BROAD trials already converted to the flat form (scripts/broad_hdf5.py) and
// prints one JSON line per trial and a last line with the mean.
//   broad_eval_core [--filter NAME] [--param NAME=VALUE]... [--no-mag] [--dump-dir DIR]
//                   TRIAL_NAME=FLAT_FILE...
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "imu_fusion/orientation/broad_trial.h"

using namespace imu_fusion::orientation;

namespace {
int usage(const char* msg) {
  std::fprintf(stderr, "broad_eval_core: %s\nusage: broad_eval_core [--filter NAME] [--param NAME=VALUE]... "
                       "[--no-mag] [--dump-dir DIR] TRIAL=FLAT_FILE...\n", msg);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string filter_name = defaultOrientationFilterName();
  std::vector<std::pair<std::string, double>> params;
  std::vector<std::pair<std::string, std::string>> trials;
  std::string dump_dir;
  bool use_mag = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--filter" && i + 1 < argc) {
      filter_name = argv[++i];
    } else if (a == "--param" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return usage(("bad --param " + kv).c_str());
      char* end = nullptr;
      const double v = std::strtod(kv.c_str() + eq + 1, &end);
      if (end == kv.c_str() + eq + 1 || *end != '\0') return usage(("bad value in --param " + kv).c_str());
      params.emplace_back(kv.substr(0, eq), v);
    } else if (a == "--no-mag") {
      use_mag = false;
    } else if (a == "--dump-dir" && i + 1 < argc) {
      dump_dir = argv[++i];
    } else if (a.rfind("--", 0) == 0) {
      return usage(("unknown option " + a).c_str());
    } else {
      const auto eq = a.find('=');
      if (eq == std::string::npos) return usage(("expected TRIAL=FILE, got " + a).c_str());
      trials.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    }
  }
  if (trials.empty()) return usage("no trials");
  auto filter = makeOrientationFilter(filter_name);
  if (!filter) return usage(("unknown filter " + filter_name).c_str());
  for (const auto& p : params) {
    if (!filter->setParam(p.first, p.second)) return usage(("filter " + filter_name + " has no parameter " + p.first).c_str());
  }
  double sum_t = 0, sum_h = 0, sum_i = 0;
  for (const auto& tr : trials) {
    BroadTrial trial;
    std::string err;
    if (!loadBroadFlat(tr.second, &trial, &err)) {
      std::fprintf(stderr, "broad_eval_core: %s\n", err.c_str());
      return 1;
    }
    trial.name = tr.first;
    const auto est = runBroadTrial(*filter, trial, use_mag);
    const BroadScore s = scoreBroad(est, trial);
    std::printf("{\"trial\": \"%s\", \"total_rmse_deg\": %.4f, \"heading_rmse_deg\": %.4f, "
                "\"inclination_rmse_deg\": %.4f}\n",
                trial.name.c_str(), s.total_rmse_deg, s.heading_rmse_deg, s.inclination_rmse_deg);
    std::fflush(stdout);
    sum_t += s.total_rmse_deg;
    sum_h += s.heading_rmse_deg;
    sum_i += s.inclination_rmse_deg;
    if (!dump_dir.empty()) {
      const std::string path = dump_dir + "/" + trial.name + ".csv";
      std::FILE* f = std::fopen(path.c_str(), "w");
      if (f == nullptr) {
        std::fprintf(stderr, "broad_eval_core: cannot write %s\n", path.c_str());
        return 1;
      }
      std::fprintf(f, "w,x,y,z\n");
      for (const auto& q : est) std::fprintf(f, "%.9f,%.9f,%.9f,%.9f\n", q.w, q.x, q.y, q.z);
      std::fclose(f);
    }
  }
  const double n = static_cast<double>(trials.size());
  std::printf("{\"mean\": {\"total_rmse_deg\": %.4f, \"heading_rmse_deg\": %.4f, \"inclination_rmse_deg\": %.4f}, "
              "\"trials\": %zu}\n", sum_t / n, sum_h / n, sum_i / n, trials.size());
  return 0;
}
