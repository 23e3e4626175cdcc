#include "gps_nmea_bridge/log_reader.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace gps_nmea {

bool read_file(const std::string& path, std::string* content, std::string* error) {
  content->clear();
  const bool use_stdin = path == "-";
  std::FILE* f = use_stdin ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    *error = path + ": " + std::strerror(errno);
    return false;
  }
  char chunk[65536];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) content->append(chunk, n);
  const bool failed = std::ferror(f) != 0;
  if (!use_stdin) std::fclose(f);
  if (failed) {
    *error = path + ": read error";
    return false;
  }
  return true;
}

}  // namespace gps_nmea
