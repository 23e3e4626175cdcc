// PX4 ULog reader (see ulog_reader.h for the layout handled).
#include "baro_altitude/ulog_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace baro_altitude {

namespace {

size_t baseTypeSize(const std::string& t) {
  if (t == "int8_t" || t == "uint8_t" || t == "bool" || t == "char") return 1;
  if (t == "int16_t" || t == "uint16_t") return 2;
  if (t == "int32_t" || t == "uint32_t" || t == "float") return 4;
  if (t == "int64_t" || t == "uint64_t" || t == "double") return 8;
  return 0;
}

template <typename T>
T readAs(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// "[n]" of an array type: n in 1..max, false otherwise (no digits, trailing text, overflow).
bool parseCount(const char* text, size_t max, int* count) {
  if (*text < '0' || *text > '9') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(text, &end, 10);
  if (errno != 0 || end[0] != ']' || end[1] != '\0' || n == 0 || n > max) return false;
  *count = static_cast<int>(n);
  return true;
}

}  // namespace

bool ULogReader::flatten(const std::string& format_name, const std::string& prefix, size_t base,
                         std::map<std::string, ULogField>& out, size_t& size, int depth) {
  if (depth > 8) return false;  // nested formats cannot legitimately be this deep
  const auto it = formats_.find(format_name);
  if (it == formats_.end()) return false;
  size_t offset = base;
  const std::string& body = it->second;
  size_t pos = 0;
  while (pos < body.size()) {
    size_t end = body.find(';', pos);
    if (end == std::string::npos) end = body.size();
    const std::string item = body.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty()) continue;
    // every subscription flattens its format again: bounded over the whole file
    if (flatten_items_left_ == 0) return false;
    --flatten_items_left_;
    const size_t space = item.find(' ');
    if (space == std::string::npos) return false;
    std::string type = item.substr(0, space);
    const std::string name = item.substr(space + 1);
    // a record is one D message's payload: no field, and no array count, can exceed it
    const size_t room = kMaxRecordBytes - offset;
    int count = 1;
    const size_t bracket = type.find('[');
    if (bracket != std::string::npos) {
      if (!parseCount(type.c_str() + bracket + 1, room, &count)) return false;
      type = type.substr(0, bracket);
    }
    size_t element = baseTypeSize(type);
    if (element == 0) {
      // Nested format: flatten each array element as name[i].field (name.field for one).
      for (int i = 0; i < count; ++i) {
        size_t nested = 0;
        const std::string p = prefix + name + (count > 1 ? "[" + std::to_string(i) + "]" : "") + ".";
        if (!flatten(type, p, offset, out, nested, depth + 1)) return false;
        // an empty nested format would make the element count free: refused
        if (nested == 0) return false;
        offset += nested;
      }
      continue;
    }
    if (element * static_cast<size_t>(count) > room) return false;
    ULogField f;
    f.name = prefix + name;
    f.type = type;
    f.array_size = count;
    f.offset = offset;
    f.element_size = element;
    if (name.rfind("_padding", 0) != 0) out[f.name] = f;
    offset += element * count;
  }
  size = offset - base;
  return true;
}

bool ULogReader::open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error_ = "cannot open " + path;
    return false;
  }
  std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!parse(std::move(bytes))) {
    error_ = path + ": " + error_;
    return false;
  }
  return true;
}

bool ULogReader::parse(std::vector<uint8_t> bytes) {
  data_ = std::move(bytes);
  formats_.clear();
  subscriptions_.clear();
  flatten_items_left_ = kMaxFormatItems;
  static const uint8_t kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
  if (data_.size() < 16 || std::memcmp(data_.data(), kMagic, 7) != 0) {
    error_ = "not a ULog file (bad magic)";
    return false;
  }
  version_ = data_[7];
  start_timestamp_us_ = readAs<uint64_t>(&data_[8]);

  size_t pos = 16;
  while (pos + 3 <= data_.size()) {
    const uint16_t size = readAs<uint16_t>(&data_[pos]);
    const char type = static_cast<char>(data_[pos + 2]);
    const size_t payload = pos + 3;
    if (payload + size > data_.size()) break;  // truncated last message (log cut off): stop there
    const uint8_t* p = &data_[payload];
    switch (type) {
      case 'B':
        if (size >= 16 && (p[8] & 0x01)) {
          error_ = "ULog with appended data (incompat flag) is not supported";
          return false;
        }
        break;
      case 'F': {
        const std::string s(reinterpret_cast<const char*>(p), size);
        const size_t colon = s.find(':');
        if (colon != std::string::npos) formats_[s.substr(0, colon)] = s.substr(colon + 1);
        break;
      }
      case 'A': {
        if (size < 4) break;
        Subscription sub;
        sub.multi_id = p[0];
        const uint16_t msg_id = readAs<uint16_t>(p + 1);
        sub.name.assign(reinterpret_cast<const char*>(p + 3), size - 3);
        size_t record_size = 0;
        if (!flatten(sub.name, "", 0, sub.topic.fields_, record_size, 0)) {
          error_ = flatten_items_left_ == 0
                       ? "the formats expand to more than " + std::to_string(kMaxFormatItems) + " fields"
                       : "no usable format for subscribed topic " + sub.name;
          return false;
        }
        subscriptions_[msg_id] = std::move(sub);
        break;
      }
      case 'R': break;  // unsubscription: records already read stay valid
      case 'D': {
        if (size < 2) break;
        const uint16_t msg_id = readAs<uint16_t>(p);
        auto it = subscriptions_.find(msg_id);
        if (it != subscriptions_.end()) it->second.topic.records_.emplace_back(p + 2, size - 2u);
        break;
      }
      default: break;  // I, M, P, Q, L, C, S, O: not needed here
    }
    pos = payload + size;
  }
  error_.clear();
  return true;
}

std::vector<ULogReader::TopicInfo> ULogReader::topics() const {
  std::vector<TopicInfo> out;
  for (const auto& kv : subscriptions_) out.push_back({kv.second.name, kv.second.multi_id, kv.second.topic.size()});
  return out;
}

const ULogReader::Topic* ULogReader::topic(const std::string& name, int multi_id) const {
  for (const auto& kv : subscriptions_)
    if (kv.second.name == name && kv.second.multi_id == multi_id) return &kv.second.topic;
  return nullptr;
}

double ULogReader::Topic::value(size_t i, const std::string& field, int index) const {
  const auto it = fields_.find(field);
  if (it == fields_.end() || i >= records_.size() || index < 0 || index >= it->second.array_size) return NAN;
  const ULogField& f = it->second;
  const size_t off = f.offset + static_cast<size_t>(index) * f.element_size;
  if (off + f.element_size > records_[i].second) return NAN;
  const uint8_t* p = records_[i].first + off;
  const std::string& t = f.type;
  if (t == "float") return readAs<float>(p);
  if (t == "double") return readAs<double>(p);
  if (t == "uint64_t") return static_cast<double>(readAs<uint64_t>(p));
  if (t == "int64_t") return static_cast<double>(readAs<int64_t>(p));
  if (t == "uint32_t") return readAs<uint32_t>(p);
  if (t == "int32_t") return readAs<int32_t>(p);
  if (t == "uint16_t") return readAs<uint16_t>(p);
  if (t == "int16_t") return readAs<int16_t>(p);
  if (t == "uint8_t" || t == "bool" || t == "char") return p[0];
  if (t == "int8_t") return static_cast<int8_t>(p[0]);
  return NAN;
}

uint64_t ULogReader::Topic::timestamp(size_t i) const {
  const auto it = fields_.find("timestamp");
  if (it != fields_.end() && it->second.type == "uint64_t" && i < records_.size() &&
      it->second.offset + 8 <= records_[i].second)
    return readAs<uint64_t>(records_[i].first + it->second.offset);  // exact, as logged
  // another type: only a finite, non-negative value that fits converts
  const double v = value(i, "timestamp");
  if (!(v >= 0.0) || v >= 18446744073709551616.0) return 0;
  return static_cast<uint64_t>(v);
}

}  // namespace baro_altitude
