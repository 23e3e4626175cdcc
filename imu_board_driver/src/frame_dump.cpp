// frame_dump [--dst P|C|any] FILE|-: decodes a raw capture of the board's serial line and prints one
// JSON line per frame, then {"counters": {...}}. Data frames list their known fields
// (integers as integers), other frames their payload as "text".
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "imu_board_driver/frame_decoder.h"

namespace {

void appendJsonString(std::string& out, std::string_view s) {
  out += '"';
  for (const char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u >= 0x7F) {  // never in a decoded frame; kept safe anyway
      char esc[8];
      std::snprintf(esc, sizeof(esc), "\\u%04x", u);
      out += esc;
    } else {
      out += c;
    }
  }
  out += '"';
}

void appendNumber(std::string& out, double v, bool integral) {
  char tmp[40];
  std::to_chars_result r;
  if (integral) {
    r = std::to_chars(tmp, tmp + sizeof(tmp), static_cast<long long>(v));
  } else {
    r = std::to_chars(tmp, tmp + sizeof(tmp), v);  // shortest round-trip form
  }
  out.append(tmp, r.ptr);
}

void appendFrame(std::string& out, imu_board::FrameDecoder& decoder, const imu_board::Frame& f,
                 imu_board::DataFields& fields) {
  out += "{\"dst\": ";
  appendJsonString(out, std::string_view(&f.dst, 1));
  out += ", \"src\": ";
  appendJsonString(out, std::string_view(&f.src, 1));
  out += ", \"code\": ";
  appendJsonString(out, std::string_view(&f.code, 1));
  if (decoder.parseData(f, fields)) {
    out += ", \"fields\": {";
    bool first = true;
    for (int i = 0; i < imu_board::kFieldCount; ++i) {
      const auto id = static_cast<imu_board::FieldId>(i);
      if (!fields.has(id)) continue;
      if (!first) out += ", ";
      first = false;
      appendJsonString(out, imu_board::fieldName(id));
      out += ": ";
      appendNumber(out, fields.get(id), fields.isIntegral(id));
    }
    out += '}';
  } else {
    out += ", \"text\": ";
    appendJsonString(out, f.payload_view());
  }
  out += "}\n";
}

}  // namespace

int main(int argc, char** argv) {
  imu_board::DecoderConfig config;  // the driver's view: frames to P only
  const char* input = nullptr;
  bool usage_error = false;
  bool help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      help = true;
    } else if (arg == "--dst" && i + 1 < argc) {
      const std::string dst = argv[++i];
      if (dst == "any") {
        config.accept_dst = '\0';
      } else if (dst.size() == 1) {
        config.accept_dst = dst[0];
      } else {
        usage_error = true;
      }
    } else if (input == nullptr) {
      input = argv[i];
    } else {
      usage_error = true;
    }
  }
  if (help || usage_error || input == nullptr) {
    std::fprintf(help ? stdout : stderr,
                 "usage: frame_dump [--dst P|C|any] FILE|-\n"
                 "Decodes a raw capture of the board's serial line (board-protocol.md) and\n"
                 "prints one JSON line per frame, then a line {\"counters\": {...}}.\n"
                 "--dst: accepted destination, default P (what the driver accepts); 'C' for\n"
                 "a capture of the commands sent to the board, 'any' for both.\n");
    return help ? 0 : 2;
  }
  std::FILE* in = stdin;
  const bool from_stdin = std::strcmp(input, "-") == 0;
  if (!from_stdin) {
    in = std::fopen(input, "rb");
    if (in == nullptr) {
      std::fprintf(stderr, "frame_dump: cannot open %s: %s\n", input, std::strerror(errno));
      return 1;
    }
  }
  imu_board::FrameDecoder decoder(config);
  std::vector<imu_board::Frame> frames;
  frames.reserve(1024);
  imu_board::DataFields fields;
  std::vector<char> chunk(1 << 16);
  std::string out;
  out.reserve(1 << 20);
  bool read_error = false;
  for (;;) {
    const size_t n = std::fread(chunk.data(), 1, chunk.size(), in);
    if (n > 0) decoder.feed(chunk.data(), n, frames);
    if (n < chunk.size()) {
      read_error = std::ferror(in) != 0;
      if (read_error || std::feof(in)) break;
    }
    for (const auto& f : frames) appendFrame(out, decoder, f, fields);
    frames.clear();
    if (out.size() > (1 << 19)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  }
  decoder.finish(frames);
  for (const auto& f : frames) appendFrame(out, decoder, f, fields);
  out += "{\"counters\": ";
  out += decoder.countersJson();
  out += "}\n";
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  if (!from_stdin) std::fclose(in);
  if (read_error) {
    std::fprintf(stderr, "frame_dump: read error on %s\n", input);
    return 1;
  }
  return 0;
}
