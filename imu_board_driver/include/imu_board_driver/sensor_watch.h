// Per-sensor health from the arrival of its readings and from the board's status flags.
//
// A sensor whose readings stop arriving is WARN after warn_after_s of silence and ERROR
// after error_after_s, and OK again at its next reading. The board's `st` field (thesis
// table 12, board-protocol.md section 4) says more where the firmware sends it: a sensor
// the board reports in error or not found is ERROR whatever arrives.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace imu_board {

enum class SensorHealth : uint8_t { kNotSeen, kOk, kWarn, kError };

const char* toString(SensorHealth health);

// The elements of the `st` field, in the thesis's order.
enum class BoardElement : uint8_t { kAccelerometer, kMagnetometer, kGyroscope, kBarometer, kGps, kSdCard };
constexpr int kBoardElements = 6;

// One character of `st`: '0' not initialised, '1' configured, '2' connected, '5' working,
// 'A' error, 'B' not found.
struct BoardStatus {
  char code[kBoardElements] = {0, 0, 0, 0, 0, 0};  // 0: never reported
  bool known() const { return code[0] != 0; }
  // Parses the six characters; false (status unchanged) for anything else.
  bool parse(const char* text, std::size_t len);
  // Finds an `st:` pair in a D frame's payload and parses it; false when there is none
  // or it is not six status characters.
  bool parsePayload(std::string_view payload);
  static const char* describe(char code);  // "working", "not found", ...
  // The element is reported in error or not found.
  bool failed(BoardElement e) const {
    const char c = code[static_cast<int>(e)];
    return c == 'A' || c == 'B';
  }
};

class SensorWatch {
 public:
  SensorWatch(double warn_after_s, double error_after_s)
      : warn_after_s_(warn_after_s), error_after_s_(error_after_s) {}

  // A reading arrived at steady time now_s.
  void seen(double now_s) {
    last_s_ = now_s;
    ever_ = true;
  }
  // Health at steady time now_s, from silence alone.
  SensorHealth health(double now_s) const;
  double silentS(double now_s) const { return ever_ ? now_s - last_s_ : -1.0; }
  // Forget the last reading (the port was reopened): silence counts from now_s.
  void restart(double now_s) {
    if (ever_) last_s_ = now_s;
  }

 private:
  double warn_after_s_, error_after_s_;
  double last_s_ = 0;
  bool ever_ = false;
};

}  // namespace imu_board
