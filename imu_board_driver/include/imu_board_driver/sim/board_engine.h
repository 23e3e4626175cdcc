// The board's side of the protocol, common to the simulated flight and the replay of a
// recording: receives command frames (decoded with the driver's own FrameDecoder,
// destination 'C'), encodes frames with the firmware's encoder (frame_encoder.h),
// applies the fault plan to what it writes, and counts everything.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"
#include "imu_board_driver/sim/fault_plan.h"
#include "imu_board_driver/sim/output_queue.h"

namespace imu_board {
namespace sim {

struct LineConfig {
  bool frame_checksum = true;      // "*HH" after every frame (protocol extension)
  bool crlf = true;                // CR LF after every frame, as the firmware does
  uint32_t ts_start_us = 1000000;  // board clock at power-on (wraps at 2^32)
  uint16_t n_start = 0;            // the first D frame carries n_start + 1
  double clock_drift_ppm = 0.0;    // board crystal error: ts runs fast by this
  bool stream_on_start = true;     // stream at once (the board's button); else wait for S1
  FaultPlan faults;
  uint64_t seed = 1;
};

struct BoardCounters {
  uint64_t ticks = 0;               // sensor samples taken
  uint64_t data_frames = 0;         // D frames produced (n values used)
  uint64_t gps_frames = 0;          // G frames produced
  uint64_t text_frames = 0;         // L and E frames produced
  uint64_t dropped_by_fault = 0;    // frames not written (drop fault, disconnect)
  uint64_t truncated_by_fault = 0;
  uint64_t garbled_by_fault = 0;    // wrong-baud noise instead of the frame
  uint64_t garbage_bytes = 0;
  uint64_t commands = 0;            // valid commands received
  uint64_t bad_commands = 0;        // frames to the board that were not a valid command
};

class BoardEngine {
 public:
  explicit BoardEngine(const LineConfig& line);
  virtual ~BoardEngine() = default;

  // Bytes received from the host.
  void receive(const char* data, size_t n);
  // Produces everything due at board time <= t_s into out.
  virtual void runUntil(double t_s, OutputQueue& out) = 0;
  // Nothing more will be produced except still data (flight over, replay ended).
  virtual bool finished() const = 0;
  // While the line is down (disconnect fault) frames are produced but lost.
  void setLineDown(bool down) { line_down_ = down; }
  // Disconnect faults of the plan, for the runner.
  const FaultPlan& faults() const { return line_.faults; }

  const BoardCounters& counters() const { return counters_; }
  const DecoderCounters& commandDecoderCounters() const { return decoder_.counters(); }
  bool streaming() const { return streaming_; }

 protected:
  struct Command {
    char code;
    uint32_t arg;
  };
  // Commands received since the last call, in order.
  void takeCommands(std::vector<Command>& out);

  uint32_t tsAt(double t_board_s) const;
  uint16_t nextN() { return static_cast<uint16_t>(++n_); }
  uint16_t lastN() const { return static_cast<uint16_t>(n_); }
  // Emits a D frame from a payload writer, or a text frame (G/L/E), at board time t
  // (which decides the faults that act on it).
  void emitData(const DataFrameWriter& w, double t_s, OutputQueue& out);
  void emitText(char code, const char* text, size_t len, double t_s, OutputQueue& out);
  void emitLog(char code, const std::string& text, double t_s, OutputQueue& out) {
    emitText(code, text.data(), text.size(), t_s, out);
  }
  // Applies the faults whose time has come (garbage is written here).
  void applyFaults(double t_s, OutputQueue& out);

  LineConfig line_;
  BoardCounters counters_;
  bool streaming_ = false;

 private:
  void emitEncoded(const char* frame, size_t len, char code, double t_s, OutputQueue& out);

  FrameDecoder decoder_;
  std::vector<Frame> frames_;
  std::vector<Command> pending_;
  uint32_t n_ = 0;
  size_t next_fault_ = 0;
  uint64_t drop_left_ = 0, truncate_left_ = 0;
  double wrongbaud_until_s_ = -1.0;
  bool line_down_ = false;
  std::mt19937_64 fault_rng_;
  std::vector<char> scratch_;
};

}  // namespace sim
}  // namespace imu_board
