// Reading the calibration tools' CSV recordings: comma-separated numbers, one sample a
// line, an optional header line (the first line, when it is not numeric), blank lines
// and lines starting with '#' skipped.
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace imu_fusion {
namespace calibration {

struct CsvTable {
  std::vector<std::string> header;           // empty without a header line
  std::vector<std::vector<double>> rows;     // every row has the same column count
};

// False with a message naming the line on a missing file, a non-numeric or non-finite
// field (nan, inf, out of double's range), a row with fewer than min_columns columns or
// a column count that differs from the first row.
bool readCsvTable(const std::string& path, std::size_t min_columns, CsvTable& table, std::string& error);
// The same from a stream; `name` starts the error messages ("name:line: ...").
bool readCsvTable(std::istream& in, const std::string& name, std::size_t min_columns, CsvTable& table,
                  std::string& error);

}  // namespace calibration
}  // namespace imu_fusion
