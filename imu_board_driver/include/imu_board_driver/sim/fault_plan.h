// Faults the virtual board injects into its serial line, parsed from a text spec:
//   "garbage@20:1000000, drop@30:50, truncate@40:20, disconnect@60:3, wrongbaud@80:2"
// kind@TIME_S:AMOUNT, separated by ',' ';' or spaces. TIME_S is board time since the
// virtual board started (s). AMOUNT: garbage = random bytes written at once between
// frames; drop = D frames not written (their n is used: the host sees a gap);
// truncate = frames cut short (no end); disconnect = seconds the pty is gone (master
// closed, symlink removed, then a new pty at the same path); wrongbaud = seconds
// during which every frame arrives as line noise, like a wrong baud rate.
#pragma once

#include <string>
#include <vector>

namespace imu_board {
namespace sim {

struct Fault {
  enum class Kind { kGarbage, kDrop, kTruncate, kDisconnect, kWrongBaud };
  Kind kind;
  double at_s;
  double amount;  // bytes, frames or seconds, see above
};

struct FaultPlan {
  std::vector<Fault> faults;  // sorted by time

  // Parses the spec; false with a message naming the bad item.
  bool parse(const std::string& spec, std::string& error);
  std::string describe() const;
};

const char* faultKindName(Fault::Kind kind);

}  // namespace sim
}  // namespace imu_board
