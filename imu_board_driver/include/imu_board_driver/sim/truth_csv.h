// Writes the truth of every sample (or every n-th) as CSV, one line per sample, with a
// header naming each column and its unit. Buffered C stdio, no allocation per line.
#pragma once

#include <cstdio>
#include <string>

#include "imu_board_driver/sim/simulated_board.h"

namespace imu_board {
namespace sim {

class TruthCsvWriter {
 public:
  TruthCsvWriter() = default;
  ~TruthCsvWriter();
  TruthCsvWriter(const TruthCsvWriter&) = delete;
  TruthCsvWriter& operator=(const TruthCsvWriter&) = delete;

  // Opens (truncates) the file and writes the header; false with errno text on failure.
  bool open(const std::string& path, unsigned every_n, std::string& error);
  void write(const TruthSample& s);
  void close();
  bool isOpen() const { return file_ != nullptr; }
  unsigned long long lines() const { return lines_; }

  static const char* header();

 private:
  std::FILE* file_ = nullptr;
  unsigned every_n_ = 1;
  unsigned long long count_ = 0, lines_ = 0;
};

}  // namespace sim
}  // namespace imu_board
