// The ground station's state (what the page shows) and the encoding of every server ->
// client message of the protocol (README "Protocol"). ROS-free: the node fills State
// from its subscriptions, the server encodes snapshots of it.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ground_station/attitude.h"

namespace ground_station {

constexpr int kProtocolVersion = 1;
// Bounds on what enters the state from the ROS side, so that a state message is bounded
// whatever the topics carry (README "Safety").
constexpr std::size_t kMaxCounters = 64;
constexpr std::size_t kMaxKeyLength = 64;
constexpr std::size_t kMaxValueLength = 128;
constexpr std::size_t kMaxTextLength = 1024;  // console text, driver message, file names

struct GpsState {
  std::optional<double> time_utc_s;  // seconds of the UTC day
  std::optional<double> lat_deg, lon_deg, alt_msl_m, hdop, vdop, speed_mps, course_deg;
  std::optional<int> sats, fix_quality, fix_mode;
  std::string status;  // "no_fix", "fix", "sbas_fix", "gbas_fix" from gps/fix; empty = unknown
};

// The board's own estimate (the driver's board/* topics), beside the stack's.
struct BoardEstimateState {
  std::optional<Quat> orientation;        // board/attitude, body -> ENU
  std::optional<Vec3> raw_rpy_rad;        // board/euler_raw
  std::optional<double> baro_alt_m;       // board/altitude, MSL
  std::optional<double> lat_deg, lon_deg, alt_m;  // board/fix, altitude above the ellipsoid
  std::optional<Vec3> velocity_enu_mps;   // board/velocity
  std::optional<double> stamp_s;          // newest of them
};

struct State {
  double stamp_s = 0.0;  // ROS time of the newest message that went into the state
  std::optional<Quat> orientation;  // imu/data, body -> ENU
  std::optional<Vec3> accel_mps2, gyro_rads, mag_t;
  GpsState gps;
  std::optional<Vec3> gps_enu_m, fused_enu_m;
  std::optional<double> baro_alt_m, gps_alt_m, fused_alt_m;
  BoardEstimateState board;
  bool have_driver = false;
  std::vector<std::pair<std::string, std::string>> driver_counters;  // bounded, see above
  int driver_level = 0;
  std::string driver_message;
  bool recording = false;
  std::string recording_file;
};

// Cuts s to at most max bytes without splitting a UTF-8 sequence.
std::string truncateUtf8(std::string_view s, std::size_t max);

// "hh:mm:ss.ss" of a time of day in seconds; empty when not finite or outside a day.
std::string formatTimeOfDay(double s);

// {"type":"state",...}: raw angles from accel_mps2 + mag_t with declination_rad.
std::string encodeState(const State& s, double declination_rad);
std::string encodeHello(bool allow_commands, int rate_hz);
// level: "debug|info|warn|error|fatal"; source: "board" | "rosout"
std::string encodeConsole(std::string_view source, std::string_view level, std::string_view text, double stamp_s);
std::string encodeCommandResult(std::string_view frame, bool ok, std::string_view message);
// One frame of the board (the driver's board/frames) for the frame console: its code
// (D, G, E, L) and its text, cut at kMaxTextLength.
std::string encodeFrame(char code, std::string_view text, double stamp_s);
// The board's answer to a request the page sent (R1..R3): the D frame that followed it.
std::string encodeCommandAnswer(std::string_view request, std::string_view text, double stamp_s);
// Which request a D frame answers: R2/R3 answers carry no raw sensor fields, R1's do;
// 0 when it answers none of them.
int answeredRequest(std::string_view payload, int pending_kind);
std::string encodeRecordResult(bool on, bool ok, std::string_view message, std::string_view file);
// Not one of the protocol's normal messages: sent once just before the server closes a
// connection for a protocol error (oversize or malformed message), so the page can say why.
std::string encodeError(std::string_view message);

// ---- client -> server
constexpr std::size_t kMaxClientMessageBytes = 4096;
constexpr int kMinRateHz = 1, kMaxRateHz = 50, kDefaultRateHz = 10;
int clampRateHz(double hz);

struct ClientMessage {
  enum class Type { kRate, kCommand, kRecord } type = Type::kRate;
  int rate_hz = kDefaultRateHz;  // kRate, clamped
  std::string frame;             // kCommand (at most 64 bytes: no board command is longer)
  bool record_on = false;        // kRecord
};
// false with the reason when the message is not one of the protocol's.
bool parseClientMessage(std::string_view text, ClientMessage* out, std::string* error);

}  // namespace ground_station
