// nmea_dump [--require-checksum] FILE|- : decodes an NMEA log and prints one JSON line
// per epoch, then one line of counters (format in README.md). Lines starting with '#'
// are comments. Exit status 0, or 2 on a usage or read error.
#include <cstdio>
#include <cstring>
#include <string>

#include "gps_nmea_bridge/fix_json.h"
#include "gps_nmea_bridge/log_reader.h"
#include "gps_nmea_bridge/nmea_stream.h"

int main(int argc, char** argv) {
  gps_nmea::ParserOptions options;
  const char* path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--require-checksum") == 0) {
      options.require_checksum = true;
    } else if (path == nullptr && (argv[i][0] != '-' || argv[i][1] == '\0')) {
      path = argv[i];
    } else {
      path = nullptr;
      break;
    }
  }
  if (path == nullptr) {
    std::fprintf(stderr, "usage: nmea_dump [--require-checksum] FILE|-\n");
    return 2;
  }
  std::string content, error;
  if (!gps_nmea::read_file(path, &content, &error)) {
    std::fprintf(stderr, "nmea_dump: %s\n", error.c_str());
    return 2;
  }
  gps_nmea::NmeaStream stream(options);
  gps_nmea::CommentFilter comments;
  auto print = [](const gps_nmea::Fix& fix) {
    const std::string line = gps_nmea::fix_to_json(fix);
    std::fputs(line.c_str(), stdout);
    std::fputc('\n', stdout);
  };
  comments.feed(content.data(), content.size(), [&](const char* data, std::size_t size) {
    stream.feed(data, size, 0.0, print);
  });
  stream.finish(print);

  const auto& p = stream.parser().counters();
  const auto& s = stream.splitter().counters();
  std::printf(
      "{\"sentences\": %llu, \"bad_checksum\": %llu, \"no_checksum\": %llu, "
      "\"unknown\": %llu, \"epochs\": %llu}\n",
      static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.bad_checksum),
      static_cast<unsigned long long>(p.no_checksum),
      static_cast<unsigned long long>(p.unknown + p.proprietary),
      static_cast<unsigned long long>(stream.assembler().counters().epochs));
  // The finer counters go to stderr so that stdout keeps the documented format.
  std::fprintf(stderr,
               "nmea_dump: decoded %llu (repaired %llu), proprietary %llu, unknown %llu, malformed %llu, "
               "too short %llu, truncated %llu, over-long %llu, noise bytes %llu, late %llu\n",
               static_cast<unsigned long long>(p.decoded),
               static_cast<unsigned long long>(p.repaired),
               static_cast<unsigned long long>(p.proprietary),
               static_cast<unsigned long long>(p.unknown),
               static_cast<unsigned long long>(p.malformed),
               static_cast<unsigned long long>(p.too_short),
               static_cast<unsigned long long>(s.truncated),
               static_cast<unsigned long long>(s.overlong),
               static_cast<unsigned long long>(s.noise_bytes),
               static_cast<unsigned long long>(stream.assembler().counters().late));
  return 0;
}
