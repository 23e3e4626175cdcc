#include "imu_board_driver/sim/board_engine.h"

#include <cmath>
#include <cstdlib>

namespace imu_board {
namespace sim {
namespace {
DecoderConfig boardSideDecoder() {
  DecoderConfig c;
  c.accept_dst = kBoardAddress;  // commands are addressed to the board
  return c;
}
}  // namespace

BoardEngine::BoardEngine(const LineConfig& line)
    : line_(line), streaming_(line.stream_on_start), decoder_(boardSideDecoder()),
      n_(line.n_start), fault_rng_(line.seed * 0xD1B54A32D192ED03ull + 0x7007) {
  frames_.reserve(16);
  pending_.reserve(16);
  scratch_.reserve(512);
}

void BoardEngine::receive(const char* data, size_t n) {
  frames_.clear();
  // Frames to us that the decoder refused (unknown code, bad checksum, ...) get an E
  // frame like any bad command; frames to another address are none of our business.
  auto refused = [this] { return decoder_.counters().frames_dropped - decoder_.counters().wrong_destination; };
  const uint64_t refused_before = refused();
  decoder_.feed(data, n, frames_);
  if (refused() > refused_before) {
    pending_.push_back({'?', 0});
    counters_.bad_commands += refused() - refused_before;
  }
  for (const Frame& f : frames_) {
    std::string_view p = f.payload_view();
    char* end = nullptr;
    std::string text(p);
    unsigned long v = text.empty() ? 0 : std::strtoul(text.c_str(), &end, 10);
    bool number = !text.empty() && end && *end == '\0';
    bool ok = false;
    if (f.code == 'R') ok = number && v >= 1 && v <= 3;
    if (f.code == 'S') ok = number && v <= 1;
    if (f.code == 'G') ok = number && v >= 1 && v <= kMaxGatherCount;
    if (ok) {
      pending_.push_back({f.code, static_cast<uint32_t>(v)});
      ++counters_.commands;
    } else {
      pending_.push_back({'?', 0});  // answered with an E frame
      ++counters_.bad_commands;
    }
  }
}

void BoardEngine::takeCommands(std::vector<Command>& out) {
  out.clear();
  out.swap(pending_);
}

uint32_t BoardEngine::tsAt(double t) const {
  double us = std::floor(t * 1e6 * (1.0 + line_.clock_drift_ppm * 1e-6) + 0.5);
  uint64_t v = static_cast<uint64_t>(line_.ts_start_us) + static_cast<uint64_t>(us);
  return static_cast<uint32_t>(v & 0xFFFFFFFFull);
}

void BoardEngine::applyFaults(double t, OutputQueue& out) {
  const std::vector<Fault>& f = line_.faults.faults;
  while (next_fault_ < f.size() && f[next_fault_].at_s <= t) {
    const Fault& x = f[next_fault_++];
    switch (x.kind) {
      case Fault::Kind::kGarbage: {
        size_t n = static_cast<size_t>(x.amount);
        scratch_.resize(4096);
        while (n > 0) {
          size_t chunk = n < scratch_.size() ? n : scratch_.size();
          for (size_t i = 0; i < chunk; ++i) scratch_[i] = static_cast<char>(fault_rng_() & 0xFF);
          if (!line_down_) out.appendRaw(scratch_.data(), chunk);
          n -= chunk;
        }
        counters_.garbage_bytes += static_cast<uint64_t>(x.amount);
        break;
      }
      case Fault::Kind::kDrop: drop_left_ += static_cast<uint64_t>(x.amount); break;
      case Fault::Kind::kTruncate: truncate_left_ += static_cast<uint64_t>(x.amount); break;
      case Fault::Kind::kWrongBaud: wrongbaud_until_s_ = std::max(wrongbaud_until_s_, x.at_s + x.amount); break;
      case Fault::Kind::kDisconnect: break;  // the runner closes the pty
    }
  }
  if (wrongbaud_until_s_ >= 0.0 && t >= wrongbaud_until_s_) wrongbaud_until_s_ = -1.0;
}

void BoardEngine::emitEncoded(const char* frame, size_t len, char code, double t_s, OutputQueue& out) {
  (void)t_s;
  if (line_down_) {
    ++counters_.dropped_by_fault;
    return;
  }
  if (code == 'D' && drop_left_ > 0) {
    --drop_left_;
    ++counters_.dropped_by_fault;
    return;
  }
  if (wrongbaud_until_s_ >= 0.0) {
    // A receiver at the wrong baud rate sees about half as many bytes, mostly with the
    // high bit set or framing-error zeros.
    scratch_.resize(len / 2 + 1);
    for (size_t i = 0; i < scratch_.size(); ++i) {
      uint64_t r = fault_rng_();
      scratch_[i] = static_cast<char>((r & 3) == 0 ? 0x00 : (0x80 | ((r >> 8) & 0x7F)));
    }
    out.appendRaw(scratch_.data(), scratch_.size());
    ++counters_.garbled_by_fault;
    return;
  }
  if (code == 'D' && truncate_left_ > 0) {
    --truncate_left_;
    // cut somewhere after "$PCD" and before the final '*': no end, no CR LF
    size_t cut = 5 + static_cast<size_t>(fault_rng_() % (len > 12 ? len - 12 : 1));
    out.appendRaw(frame, cut < len ? cut : len / 2);
    ++counters_.truncated_by_fault;
    return;
  }
  out.appendFrame(frame, len, code);
}

void BoardEngine::emitData(const DataFrameWriter& w, double t_s, OutputQueue& out) {
  char buf[kMaxFrameLen + 8];
  size_t len = w.encode(buf, sizeof buf, kHostAddress, kBoardAddress, line_.frame_checksum, line_.crlf);
  if (len == 0) return;  // cannot happen with the fields we write (checked in tests)
  ++counters_.data_frames;
  emitEncoded(buf, len, 'D', t_s, out);
}

void BoardEngine::emitText(char code, const char* text, size_t n, double t_s, OutputQueue& out) {
  char buf[kMaxFrameLen + 8];
  size_t len = encodeFrame(buf, sizeof buf, kHostAddress, kBoardAddress, code, text,
                           n > kMaxPayloadLen ? kMaxPayloadLen : n, line_.frame_checksum, line_.crlf);
  if (len == 0) return;
  if (code == 'G') ++counters_.gps_frames; else ++counters_.text_frames;
  emitEncoded(buf, len, code, t_s, out);
}

}  // namespace sim
}  // namespace imu_board
