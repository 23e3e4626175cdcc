// virtual_board_capture: the virtual board without ROS and without a pty. Writes the
// serial stream of a whole simulated flight to a file (or stdout) as fast as it can,
// optionally the truth CSV and the true calibration. For benchmarks, frame_dump checks,
// calibration tests and offline experiments.
//
//   virtual_board_capture --out=flight.raw --duration_s=150 --seed=3 --truth_csv=truth.csv
//   virtual_board_capture --print-truth-calibration --unit=7   (only the YAML, unit 7's; add --out=... for frames too)
//   virtual_board_capture --hidden=true --session=calibration --unit=3 --seed=1003 --out=session.raw
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "imu_board_driver/sim/sim_options.h"
#include "imu_board_driver/sim/truth_csv.h"

using namespace imu_board::sim;

static void usage() {
  std::printf("usage: virtual_board_capture [--out=FILE|-] [--print-truth-calibration] [--NAME=VALUE ...]\n"
              "Options (same names as the virtual_board node's private parameters):\n");
  for (const auto& i : VirtualBoardOptions::table())
    std::printf("  --%-36s %-7s %s (default %s)\n", i.name, i.unit, i.meaning,
                VirtualBoardOptions().get(i.name).c_str());
}

int main(int argc, char** argv) {
  VirtualBoardOptions opt;
  std::string out_path = "-";
  bool out_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") { usage(); return 0; }
    if (a == "--print-truth-calibration") { opt.print_truth_calibration = true; continue; }
    if (a.rfind("--", 0) != 0 || a.find('=') == std::string::npos) {
      std::fprintf(stderr, "virtual_board_capture: bad argument '%s' (expected --name=value)\n", a.c_str());
      return 2;
    }
    std::string name = a.substr(2, a.find('=') - 2), value = a.substr(a.find('=') + 1);
    std::replace(name.begin(), name.end(), '-', '_');
    if (name == "out") { out_path = value; out_given = true; continue; }
    std::string error;
    if (!opt.set(name, value, error)) {
      std::fprintf(stderr, "virtual_board_capture: %s\n", error.c_str());
      return 2;
    }
  }
  std::string error;
  if (!opt.validate(error)) { std::fprintf(stderr, "virtual_board_capture: %s\n", error.c_str()); return 2; }
  if (!opt.replay_bag.empty()) { std::fprintf(stderr, "virtual_board_capture: replay_bag needs the ROS node\n"); return 2; }
  try {
    SimulatedBoard board(opt.sim);
    auto write_file = [&](const std::string& path, void (SimulatedBoard::*what)(std::ostream&) const) {
      if (path.empty()) return true;
      std::ofstream f(path);
      (board.*what)(f);
      if (!f) std::fprintf(stderr, "virtual_board_capture: cannot write %s\n", path.c_str());
      return static_cast<bool>(f);
    };
    if (!write_file(opt.truth_calibration_yaml, &SimulatedBoard::writeTruthYaml) ||
        !write_file(opt.site_yaml, &SimulatedBoard::writeSiteYaml))
      return 1;
    if (opt.print_truth_calibration) {
      board.writeTruthYaml(std::cout);
      std::cout.flush();
      if (!out_given) return 0;  // only the calibration was asked for
    }
    TruthCsvWriter csv;
    if (!opt.truth_csv.empty() && !csv.open(opt.truth_csv, opt.truth_csv_every_n, error)) {
      std::fprintf(stderr, "virtual_board_capture: %s\n", error.c_str());
      return 1;
    }
    if (csv.isOpen()) board.setTruthCallback([&](const TruthSample& s) { csv.write(s); });
    std::FILE* out = out_path == "-" ? stdout : std::fopen(out_path.c_str(), "wb");
    if (!out) { std::perror(out_path.c_str()); return 1; }
    OutputQueue queue(size_t(1) << 30);
    const double end_s = opt.runner.max_run_s > 0 ? opt.runner.max_run_s : board.playDuration_s();
    for (double t = 0.0; t <= end_s; t += 0.05) {
      board.runUntil(std::min(t, end_s), queue);
      if (!queue.empty() && std::fwrite(queue.data(), 1, queue.size(), out) != queue.size()) {
        std::perror("write");
        return 1;
      }
      queue.consume(queue.size());
    }
    if (out != stdout) std::fclose(out); else std::fflush(out);
    const auto& c = board.counters();
    std::fprintf(stderr,
                 "{\"frames_sent\": %llu, \"data_frames_sent\": %llu, \"gps_frames_sent\": %llu, "
                 "\"samples\": %llu, \"dropped_by_fault\": %llu, \"truncated_by_fault\": %llu, "
                 "\"garbled_by_fault\": %llu, \"garbage_bytes\": %llu, \"bytes\": %llu}\n",
                 (unsigned long long)queue.counters().frames_sent, (unsigned long long)queue.counters().data_frames_sent,
                 (unsigned long long)queue.counters().gps_frames_sent, (unsigned long long)c.ticks,
                 (unsigned long long)c.dropped_by_fault, (unsigned long long)c.truncated_by_fault,
                 (unsigned long long)c.garbled_by_fault, (unsigned long long)c.garbage_bytes,
                 (unsigned long long)queue.counters().bytes_written);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "virtual_board_capture: %s\n", e.what());
    return 1;
  }
  return 0;
}
