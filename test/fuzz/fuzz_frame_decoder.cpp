// libFuzzer target: arbitrary bytes through the board's frame decoder (imu_board_codec),
// fed in chunks whose size the first byte picks, with the host's or (first byte's top
// bit) the "any destination" configuration. Besides the sanitizers it checks what the driver relies
// on (board-protocol.md section 1, frame_decoder.h):
// - every decoded frame is well formed: payload within 240 bytes, NUL-terminated,
//   printable, DST accepted, CODE valid for the direction;
// - frames_dropped is the sum of the drop reasons; the internal buffer is bounded;
// - re-encoding a decoded frame (frame encoder, with checksum and CR LF) and decoding
//   it again gives the same frame: decoder and encoder agree;
// - D-frame fields parse into finite values only.
// Then the input, as text, goes through the ~send_frame command parser: an accepted
// command re-encodes into a frame that parses back to the same command.
// Every object is local to one call: no state leaks from one input to the next.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "imu_board_driver/board_estimate.h"
#include "imu_board_driver/command_parser.h"
#include "imu_board_driver/data_fields.h"
#include "imu_board_driver/frame.h"
#include "imu_board_driver/frame_decoder.h"
#include "imu_board_driver/frame_encoder.h"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

bool in(std::string_view set, char c) { return set.find(c) != std::string_view::npos; }

void checkFrame(const imu_board::Frame& f, const imu_board::DecoderConfig& config) {
  require(f.payload_len <= imu_board::kMaxPayloadLen);
  require(f.payload[f.payload_len] == '\0');
  for (uint16_t i = 0; i < f.payload_len; ++i) {
    require(f.payload[i] >= 0x20 && f.payload[i] <= 0x7E);
  }
  if (config.accept_dst != '\0') {
    require(f.dst == config.accept_dst);
    require(in(f.dst == imu_board::kHostAddress ? config.host_codes : config.board_codes,
               f.code));
  }
}

void checkCounters(const imu_board::FrameDecoder& decoder) {
  const imu_board::DecoderCounters& c = decoder.counters();
  require(c.frames_dropped == c.too_long + c.bad_byte + c.bad_checksum + c.truncated +
                                  c.malformed + c.wrong_destination + c.unknown_code);
  require(c.checksum_errors == c.bad_checksum);
  require(c.unknown_fields <= imu_board::FrameDecoder::kMaxUnknownHashes);
  require(decoder.unknownFieldNames().size() <= imu_board::FrameDecoder::kMaxUnknownNames);
}

// Encodes f again and decodes it with a fresh decoder of the same configuration.
void checkRoundTrip(const imu_board::Frame& f, const imu_board::DecoderConfig& config) {
  char wire[imu_board::kMaxFrameLen + 8];
  const size_t n = imu_board::encodeFrame(wire, sizeof(wire), f.dst, f.src, f.code,
                                          f.payload, f.payload_len, true, true);
  require(n > 0);
  imu_board::FrameDecoder again(config);
  std::vector<imu_board::Frame> out;
  again.feed(wire, n, out);
  again.finish(out);
  require(out.size() == 1);
  const imu_board::Frame& g = out[0];
  require(g.dst == f.dst && g.src == f.src && g.code == f.code);
  require(g.payload_view() == f.payload_view());
  require(g.had_checksum);
}

void checkFields(imu_board::FrameDecoder& decoder, const imu_board::Frame& f) {
  imu_board::DataFields fields;
  const bool is_data = decoder.parseData(f, fields);
  require(is_data == (f.code == 'D'));
  if (!is_data) {
    require(fields.present == 0);
    return;
  }
  require((fields.integral & ~fields.present) == 0);
  for (int i = 0; i < imu_board::kFieldCount; ++i) {
    if (fields.present & (uint64_t{1} << i)) require(std::isfinite(fields.value[i]));
  }
}

void decodeAll(const uint8_t* data, size_t size, const imu_board::DecoderConfig& config,
               size_t chunk) {
  imu_board::FrameDecoder decoder(config);
  std::vector<imu_board::Frame> frames;
  const char* bytes = reinterpret_cast<const char*>(data);
  for (size_t i = 0; i < size; i += chunk) {
    const size_t n = i + chunk <= size ? chunk : size - i;
    decoder.feed(bytes + i, n, frames);
    checkCounters(decoder);
  }
  decoder.finish(frames);
  checkCounters(decoder);
  require(decoder.counters().frames_decoded == frames.size());
  for (const imu_board::Frame& f : frames) {
    checkFrame(f, config);
    checkFields(decoder, f);
    checkRoundTrip(f, config);
  }
  checkCounters(decoder);
}

void checkCommand(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  imu_board::Command command;
  std::string error;
  if (!imu_board::parseCommand(text, command, error)) {
    require(!error.empty());
    return;
  }
  require(in("RGS", command.code));
  char wire[64];
  const size_t n = imu_board::encodeCommand(command, wire, sizeof(wire), true, false);
  require(n > 0);
  imu_board::Command back;
  require(imu_board::parseCommand(std::string_view(wire, n), back, error));
  require(back.code == command.code && back.arg == command.arg);
}

// The board's estimate from any fields: what is valid is finite and in its bounds, the
// quaternion unit; every group is either valid, absent or counted.
void checkEstimate(const imu_board::DataFields& fields, std::string_view text) {
  using imu_board::EstimatePart;
  imu_board::BoardEstimate e;
  imu_board::EstimateDrops drops;
  imu_board::extractBoardEstimate(fields, imu_board::EstimateLimits{}, e, drops);
  const double* values[] = {e.q_wxyz, e.euler_rad, e.euler_raw_rad, e.position_enu_m, e.velocity_enu_mps,
                            e.increment_enu_m};
  for (const double* v : values)
    for (int i = 0; i < 3; ++i) require(std::isfinite(v[i]));
  require(std::isfinite(e.lat_deg) && std::isfinite(e.lon_deg) && std::isfinite(e.alt_msl_m) &&
          std::isfinite(e.hdop) && std::isfinite(e.baro_altitude_m));
  if (e.has(EstimatePart::kQuaternion)) {
    const double* q = e.q_wxyz;
    require(std::fabs(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0) < 1e-9);
  }
  if (e.has(EstimatePart::kEuler)) require(std::fabs(e.euler_rad[1]) <= M_PI / 2 + 0.01);
  if (e.has(EstimatePart::kFix)) require(std::fabs(e.lat_deg) <= 90.0 && std::fabs(e.lon_deg) <= 180.0);
  if (e.has(EstimatePart::kHdop)) require(e.hdop > 0.0);
  require(drops.total() <= static_cast<uint64_t>(imu_board::kEstimatePartCount));
  double separation = 0;
  if (imu_board::ggaGeoidSeparation(text, separation)) require(std::isfinite(separation));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The first byte picks the read size (one read of everything, or 1..127 bytes per
  // read as from a serial port) and the destination filter, so that one pass per input
  // covers every combination over the corpus.
  const uint8_t selector = size > 0 ? data[0] : 0;
  const size_t chunk = (selector & 0x7F) == 0 ? (size > 0 ? size : 1) : (selector & 0x7F);
  imu_board::DecoderConfig config;
  if (selector & 0x80) config.accept_dst = '\0';  // any destination
  decodeAll(data, size, config, chunk);
  checkCommand(data, size);
  // The D-field parser on the raw bytes as one payload (it must cope with anything).
  imu_board::DataFields fields;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const int stored = imu_board::parseDataFields(text, fields, nullptr);
  require(stored >= 0 && stored <= imu_board::kFieldCount);
  checkEstimate(fields, text);
  return 0;
}
