// Strict CSV of numbers (the tools must not calibrate on half-parsed data).
#include "imu_fusion/calibration/csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace imu_fusion {
namespace calibration {
namespace {

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream s(line);
  while (std::getline(s, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back(std::string());
  return out;
}

bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  // a calibration is never computed from nan/inf ("nan" and "inf" are strtod numbers)
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

bool readCsvTable(const std::string& path, std::size_t min_columns, CsvTable& table, std::string& error) {
  table = CsvTable();
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  return readCsvTable(in, path, min_columns, table, error);
}

bool readCsvTable(std::istream& in, const std::string& path, std::size_t min_columns, CsvTable& table,
                  std::string& error) {
  table = CsvTable();
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const std::vector<std::string> fields = splitFields(line);
    std::vector<double> row(fields.size());
    bool numeric = true;
    for (std::size_t i = 0; i < fields.size() && numeric; ++i) numeric = parseNumber(fields[i], row[i]);
    if (!numeric) {
      if (table.rows.empty() && table.header.empty()) {
        table.header = fields;
        continue;
      }
      error = path + ":" + std::to_string(line_no) + ": not a row of numbers: " + line;
      return false;
    }
    if (row.size() < min_columns) {
      error = path + ":" + std::to_string(line_no) + ": " + std::to_string(row.size()) + " columns, need " +
              std::to_string(min_columns);
      return false;
    }
    if (!table.rows.empty() && row.size() != table.rows.front().size()) {
      error = path + ":" + std::to_string(line_no) + ": column count changed";
      return false;
    }
    table.rows.push_back(std::move(row));
  }
  if (table.rows.empty()) {
    error = path + ": no data rows";
    return false;
  }
  return true;
}

}  // namespace calibration
}  // namespace imu_fusion
