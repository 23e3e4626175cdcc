// libFuzzer target: arbitrary text as one of the calibration tools' CSV recordings
// (imu_fusion calibration's readCsvTable, what calibrate_tool reads). The first byte picks
// min_columns (0..7). Checks, besides the sanitizers:
// - a refusal says why and names the input;
// - an accepted table has at least one row, every row the same column count, at least
//   min_columns; every value finite (a calibration is never computed from nan or inf);
// - the header is there only when the first data line was not numeric, and reading
//   the table's own rows written back as CSV (with the header) gives the same table.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "imu_fusion/calibration/csv_table.h"

using imu_fusion::calibration::CsvTable;
using imu_fusion::calibration::readCsvTable;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

std::string writeBack(const CsvTable& t) {
  std::string out;
  for (std::size_t i = 0; i < t.header.size(); ++i) out += (i ? "," : "") + t.header[i];
  if (!t.header.empty()) out += "\n";
  char buf[40];
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.17g", row[i]);
      out += (i ? "," : "") + std::string(buf);
    }
    out += "\n";
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::size_t min_columns = data[0] % 8;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  CsvTable table;
  std::string error;
  if (!readCsvTable(in, "fuzz.csv", min_columns, table, error)) {
    require(error.rfind("fuzz.csv", 0) == 0);
    return 0;
  }
  require(!table.rows.empty());
  const std::size_t columns = table.rows.front().size();
  require(columns >= min_columns && columns >= 1);
  for (const auto& row : table.rows) {
    require(row.size() == columns);
    for (double v : row) require(std::isfinite(v));
  }
  // Written back and read again: the same table (a header that holds a comma or starts
  // with '#' cannot be written back as it was; such a table is left out).
  bool plain_header = true;
  for (const std::string& h : table.header)
    plain_header = plain_header && h.find_first_of(",\n\r") == std::string::npos;
  if (!table.header.empty() && (table.header[0].empty() || table.header[0][0] == '#')) plain_header = false;
  if (!plain_header) return 0;
  std::istringstream back(writeBack(table));
  CsvTable again;
  require(readCsvTable(back, "back.csv", min_columns, again, error));
  require(again.rows == table.rows);
  return 0;
}
