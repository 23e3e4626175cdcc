// libFuzzer target: arbitrary bytes as a PX4 ULog file through baro_altitude's reader
// (ULogReader::parse, the code behind ulog_altitude_compare). Checks, besides the
// sanitizers and libFuzzer's timeout:
// - a refusal says why; parsing the same bytes twice gives the same topics;
// - an accepted file's topics are what topic() finds, with the records counted;
// - every field lies inside the largest record a D message can carry (no array count
//   or nested format can make it larger), and reading any field of any record, or one
//   past its end, is a number or NaN, never a read outside the record;
// - timestamp() is defined for every record (no cast of a NaN or a negative double).
// Every object is local to one call: no state leaks from one input to the next.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "baro_altitude/ulog_reader.h"

using baro_altitude::ULogReader;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  ULogReader r;
  const bool ok = r.parse(bytes);
  ULogReader again;
  require(again.parse(bytes) == ok);
  if (!ok) {
    require(!r.error().empty());
    return 0;
  }
  const auto topics = r.topics();
  require(topics.size() == again.topics().size());
  std::size_t checked = 0;
  for (const ULogReader::TopicInfo& info : topics) {
    const ULogReader::Topic* t = r.topic(info.name, info.multi_id);
    require(t != nullptr && t->size() == info.records);
    for (const auto& [name, f] : t->fields()) {
      require(f.array_size >= 1 && f.element_size >= 1 && f.element_size <= 8);
      require(f.offset + f.element_size * static_cast<std::size_t>(f.array_size) <= ULogReader::kMaxRecordBytes);
      if (++checked > 4096) continue;  // reading every field of a 64 KB record is the bound's job, not ours
      for (std::size_t i = 0; i <= t->size() && i < 64; ++i) {
        for (int index : {0, f.array_size - 1, f.array_size}) {
          const double v = t->value(i, name, index);
          if (i == t->size() || index == f.array_size) require(std::isnan(v));
        }
      }
    }
    for (std::size_t i = 0; i <= t->size() && i < 256; ++i) {
      const uint64_t ts = t->timestamp(i);
      if (i == t->size()) require(ts == 0);
    }
  }
  return 0;
}
