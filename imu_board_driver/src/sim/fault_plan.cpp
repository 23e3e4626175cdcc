#include "imu_board_driver/sim/fault_plan.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace imu_board {
namespace sim {

const char* faultKindName(Fault::Kind k) {
  switch (k) {
    case Fault::Kind::kGarbage: return "garbage";
    case Fault::Kind::kDrop: return "drop";
    case Fault::Kind::kTruncate: return "truncate";
    case Fault::Kind::kDisconnect: return "disconnect";
    case Fault::Kind::kWrongBaud: return "wrongbaud";
  }
  return "?";
}

bool FaultPlan::parse(const std::string& spec, std::string& error) {
  faults.clear();
  std::string item;
  std::string s = spec;
  for (char& c : s)
    if (c == ',' || c == ';' || c == '\t' || c == '\n') c = ' ';
  std::istringstream in(s);
  while (in >> item) {
    size_t at = item.find('@'), colon = item.find(':');
    if (at == std::string::npos || colon == std::string::npos || colon < at) {
      error = "fault '" + item + "': expected kind@time_s:amount";
      return false;
    }
    std::string kind = item.substr(0, at);
    std::string time_text = item.substr(at + 1, colon - at - 1);
    std::string amount_text = item.substr(colon + 1);
    char* end = nullptr;
    double t = std::strtod(time_text.c_str(), &end);
    if (time_text.empty() || *end != '\0' || !std::isfinite(t) || t < 0) {
      error = "fault '" + item + "': bad time '" + time_text + "'";
      return false;
    }
    double amount = std::strtod(amount_text.c_str(), &end);
    if (amount_text.empty() || *end != '\0' || !std::isfinite(amount) || amount <= 0) {
      error = "fault '" + item + "': bad amount '" + amount_text + "'";
      return false;
    }
    Fault f{Fault::Kind::kGarbage, t, amount};
    if (kind == "garbage") f.kind = Fault::Kind::kGarbage;
    else if (kind == "drop") f.kind = Fault::Kind::kDrop;
    else if (kind == "truncate") f.kind = Fault::Kind::kTruncate;
    else if (kind == "disconnect") f.kind = Fault::Kind::kDisconnect;
    else if (kind == "wrongbaud") f.kind = Fault::Kind::kWrongBaud;
    else {
      error = "fault '" + item + "': unknown kind '" + kind +
              "' (garbage, drop, truncate, disconnect, wrongbaud)";
      return false;
    }
    if (f.kind == Fault::Kind::kGarbage && amount > 64.0 * 1024 * 1024) {
      error = "fault '" + item + "': at most 64 MiB of garbage";
      return false;
    }
    faults.push_back(f);
  }
  std::stable_sort(faults.begin(), faults.end(), [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
  return true;
}

std::string FaultPlan::describe() const {
  std::ostringstream out;
  out.precision(12);
  for (size_t i = 0; i < faults.size(); ++i)
    out << (i ? ", " : "") << faultKindName(faults[i].kind) << "@" << faults[i].at_s << ":" << faults[i].amount;
  return out.str();
}

}  // namespace sim
}  // namespace imu_board
