// A small reader of PX4 ULog files (PX4's "ULog File Format" specification):
// enough to pull logged topics out as records and read their fields by name.
//
// Layout handled: the 16-byte header (magic "ULog\x01\x12\x35", version,
// start timestamp), then messages of {uint16 size, uint8 type, payload}:
// 'B' flag bits (an appended-data flag is reported as unsupported), 'F' formats
// ("name:type field;type field;..." with arrays "type[n]" and nested formats),
// 'A' subscriptions (multi_id, msg_id, topic name), 'D' data (msg_id + the
// struct as formatted, trailing padding possibly cut). Info, parameter, logging,
// sync and dropout messages are skipped. Little-endian host assumed (x86, ARM).
// Host-only tool code (std::string/vector), not part of the portable core.
#ifndef BARO_ALTITUDE_ULOG_READER_H
#define BARO_ALTITUDE_ULOG_READER_H

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace baro_altitude {

struct ULogField {
  std::string name;
  std::string type;     // base type: float, uint64_t, ... or a nested format's name
  int array_size = 1;   // 1 for a scalar
  size_t offset = 0;    // byte offset in the record (nested fields flattened as "a.b")
  size_t element_size = 0;
};

class ULogReader {
 public:
  // Reads and indexes the whole file. On failure returns false and sets error().
  bool open(const std::string& path);
  // The same from bytes in memory (the file's whole content).
  bool parse(std::vector<uint8_t> bytes);
  // A record is one 'D' message's payload (16-bit size, minus the msg_id): a format
  // longer than that, or an array count that would make it so, is refused.
  static constexpr size_t kMaxRecordBytes = 65535 - 2;
  // Format items flattened over the whole file (all subscriptions, nested elements
  // counted each time): the sample log's 72 subscriptions have 993; a crafted file could
  // make every subscription expand a 64 KB record field by field.
  static constexpr size_t kMaxFormatItems = size_t{1} << 16;
  const std::string& error() const { return error_; }

  uint64_t startTimestampUs() const { return start_timestamp_us_; }
  int version() const { return version_; }

  // Topics that were logged (name, multi_id) and how many records each holds.
  struct TopicInfo {
    std::string name;
    int multi_id;
    size_t records;
  };
  std::vector<TopicInfo> topics() const;

  // A logged topic: records and field access by (flattened) name.
  class Topic {
   public:
    size_t size() const { return records_.size(); }
    bool hasField(const std::string& field) const { return fields_.count(field) != 0; }
    // Every field by its flattened name.
    const std::map<std::string, ULogField>& fields() const { return fields_; }
    // Field value of record i as double (numeric scalar types, or element `index` of an array).
    // NaN when the field is missing or cut off in that record.
    double value(size_t i, const std::string& field, int index = 0) const;
    // The record's "timestamp" field (us); 0 when it is missing, cut off, negative or
    // not finite (never a cast of NaN).
    uint64_t timestamp(size_t i) const;

   private:
    friend class ULogReader;
    std::map<std::string, ULogField> fields_;
    std::vector<std::pair<const uint8_t*, size_t>> records_;  // into the reader's buffer
  };

  // nullptr if the topic (with that multi_id) was not logged.
  const Topic* topic(const std::string& name, int multi_id = 0) const;

 private:
  bool flatten(const std::string& format_name, const std::string& prefix, size_t base,
               std::map<std::string, ULogField>& out, size_t& size, int depth);

  std::string error_;
  std::vector<uint8_t> data_;
  uint64_t start_timestamp_us_ = 0;
  int version_ = 0;
  std::map<std::string, std::string> formats_;  // name -> "type field;..." body
  size_t flatten_items_left_ = 0;
  struct Subscription {
    std::string name;
    int multi_id;
    Topic topic;
  };
  std::map<uint16_t, Subscription> subscriptions_;
};

}  // namespace baro_altitude

#endif  // BARO_ALTITUDE_ULOG_READER_H
