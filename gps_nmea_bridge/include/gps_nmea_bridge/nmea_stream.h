// The whole decoding chain for a byte stream: LineSplitter -> SentenceParser ->
// EpochAssembler. Used by nmea_dump, the node, the tests and the benchmark.
#pragma once

#include <string_view>

#include "gps_nmea_bridge/epoch_assembler.h"
#include "gps_nmea_bridge/line_splitter.h"
#include "gps_nmea_bridge/sentence_parser.h"

namespace gps_nmea {

class NmeaStream {
 public:
  explicit NmeaStream(ParserOptions options = {}) : parser_(options) {}

  // Raw bytes as they come off a serial line, received at `stamp`.
  template <class OnFix>
  void feed(const char* data, std::size_t size, double stamp, OnFix&& on_fix) {
    splitter_.feed(data, size, [&](std::string_view frame) { on_frame(frame, stamp, on_fix); });
  }

  // One complete sentence without line end (e.g. from an NmeaSentence message).
  template <class OnFix>
  void feed_sentence(std::string_view sentence, double stamp, OnFix&& on_fix) {
    splitter_.feed(sentence.data(), sentence.size(),
                   [&](std::string_view frame) { on_frame(frame, stamp, on_fix); });
    static const char kEnd = '\n';
    splitter_.feed(&kEnd, 1, [&](std::string_view frame) { on_frame(frame, stamp, on_fix); });
  }

  // End of input: hands out the last frame and the open epoch.
  template <class OnFix>
  void finish(OnFix&& on_fix) {
    splitter_.finish([&](std::string_view frame) { on_frame(frame, last_stamp_, on_fix); });
    assembler_.flush(on_fix);
  }

  LineSplitter& splitter() { return splitter_; }
  const LineSplitter& splitter() const { return splitter_; }
  SentenceParser& parser() { return parser_; }
  const SentenceParser& parser() const { return parser_; }
  EpochAssembler& assembler() { return assembler_; }
  const EpochAssembler& assembler() const { return assembler_; }

 private:
  template <class OnFix>
  void on_frame(std::string_view frame, double stamp, OnFix& on_fix) {
    last_stamp_ = stamp;
    if (parser_.parse(frame, &sentence_) == ParseOutcome::kDecoded) {
      assembler_.add(sentence_, stamp, on_fix);
    }
  }

  LineSplitter splitter_;
  SentenceParser parser_;
  EpochAssembler assembler_;
  Sentence sentence_;
  double last_stamp_ = 0.0;
};

}  // namespace gps_nmea
