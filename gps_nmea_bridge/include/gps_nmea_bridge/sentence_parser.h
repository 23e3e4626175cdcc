// Frame -> decoded Sentence, with the counters a user needs to judge the line quality.
#pragma once

#include <cstdint>
#include <string_view>

#include "gps_nmea_bridge/frame.h"
#include "gps_nmea_bridge/sentences.h"

namespace gps_nmea {

struct ParserOptions {
  // Reject sentences that carry no "*hh" checksum. NMEA makes the checksum optional
  // for old receivers; off by default (as gpsd), the fields must still parse.
  bool require_checksum = false;
};

enum class ParseOutcome : uint8_t {
  kDecoded,           // *sentence holds a known sentence
  kTooShort,          // not a sentence at all
  kBadChecksum,
  kChecksumMissing,   // no checksum and options.require_checksum
  kProprietary,       // "$P...": valid framing, skipped
  kUnknown,           // a sentence type (or address) this parser does not decode
  kMalformed,         // known type, but a field holds garbage
};

struct ParserCounters {
  uint64_t frames = 0;        // every frame handed to parse()
  uint64_t decoded = 0;
  uint64_t too_short = 0;
  uint64_t bad_checksum = 0;
  uint64_t no_checksum = 0;   // frames without checksum (accepted or not)
  uint64_t proprietary = 0;
  uint64_t unknown = 0;
  uint64_t malformed = 0;
  uint64_t repaired = 0;      // decoded after accepting a receiver's known field shift
};

class SentenceParser {
 public:
  explicit SentenceParser(ParserOptions options = {}) : options_(options) {}

  // Parses one frame ("$..." without line end). On kDecoded, *out holds the sentence;
  // otherwise *out is unspecified.
  ParseOutcome parse(std::string_view frame, Sentence* out);

  const ParserCounters& counters() const { return counters_; }
  const ParserOptions& options() const { return options_; }
  void set_options(const ParserOptions& options) { options_ = options; }

 private:
  ParserOptions options_;
  ParserCounters counters_;
  Fields fields_;
};

}  // namespace gps_nmea
