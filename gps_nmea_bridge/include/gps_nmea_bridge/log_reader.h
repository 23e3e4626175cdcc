// Reading NMEA logs (files, stdin): lines starting with '#' are comments (metadata in
// the recorded logs), everything else goes to the LineSplitter byte for byte.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace gps_nmea {

// Streaming: removes comment lines from a byte stream fed in arbitrary chunks.
class CommentFilter {
 public:
  // Calls out(const char* data, std::size_t size) with the non-comment bytes.
  template <class Out>
  void feed(const char* data, std::size_t size, Out&& out) {
    std::size_t run_start = 0;
    for (std::size_t i = 0; i < size; ++i) {
      const char c = data[i];
      const bool line_end = c == '\r' || c == '\n';
      if (in_comment_) {
        if (line_end) {
          in_comment_ = false;
          at_line_start_ = true;
        }
        run_start = i + 1;
        continue;
      }
      if (at_line_start_ && c == '#') {
        if (i > run_start) out(data + run_start, i - run_start);
        in_comment_ = true;
        at_line_start_ = false;
        continue;
      }
      at_line_start_ = line_end;
    }
    if (!in_comment_ && size > run_start) out(data + run_start, size - run_start);
  }

 private:
  bool at_line_start_ = true;
  bool in_comment_ = false;
};

// Reads a whole file ("-" = stdin) into *content; false (and *error set) on failure.
bool read_file(const std::string& path, std::string* content, std::string* error);

}  // namespace gps_nmea
