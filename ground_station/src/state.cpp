#include "ground_station/state.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ground_station/json.h"

namespace ground_station {

std::string truncateUtf8(std::string_view s, std::size_t max) {
  if (s.size() <= max) return std::string(s);
  std::size_t n = max;
  // step back over continuation bytes so that the cut is at a sequence boundary
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return std::string(s.substr(0, n));
}

std::string formatTimeOfDay(double s) {
  if (!std::isfinite(s) || s < 0.0 || s >= 86400.5) return {};
  long centis = std::lround(s * 100.0);
  if (centis >= 8640000) centis -= 8640000;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld.%02ld", centis / 360000, (centis / 6000) % 60,
                (centis / 100) % 60, centis % 100);
  return buf;
}

namespace {

void vec(JsonWriter& w, const char* k, const std::optional<Vec3>& v, int decimals) {
  w.key(k);
  if (!v) { w.null(); return; }
  w.beginArray();
  for (double x : *v) w.fixed(x, decimals);
  w.endArray();
}

void vecGeneral(JsonWriter& w, const char* k, const std::optional<Vec3>& v, int significant) {
  w.key(k);
  if (!v) { w.null(); return; }
  w.beginArray();
  for (double x : *v) w.general(x, significant);
  w.endArray();
}

// An attitude as "q" (w, x, y, z) and "rpy_deg", both null when unknown: the stack's and
// the board's the same way.
void attitude(JsonWriter& w, const std::optional<Quat>& q) {
  if (!q) {
    w.key("q").null();
    w.key("rpy_deg").null();
    return;
  }
  w.key("q").beginArray();
  for (double x : *q) w.fixed(x, 6);
  w.endArray();
  const Vec3 rpy = quatToRpy(*q);
  vec(w, "rpy_deg", Vec3{rpy[0] * kRadToDeg, rpy[1] * kRadToDeg, rpy[2] * kRadToDeg}, 2);
}

void opt(JsonWriter& w, const char* k, const std::optional<double>& v, int decimals) {
  w.key(k);
  if (v) w.fixed(*v, decimals); else w.null();
}

void optInt(JsonWriter& w, const char* k, const std::optional<int>& v) {
  w.key(k);
  if (v) w.integer(*v); else w.null();
}

// A diagnostics value as a number when it is one (counters, rates), else as a string.
void diagValue(JsonWriter& w, const std::string& v) {
  if (!v.empty() && v.size() < 40) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(d) && v.find_first_of("xXpPnN") == std::string::npos) {
      w.general(d, 12);
      return;
    }
  }
  w.string(v);
}

}  // namespace

std::string encodeState(const State& s, double declination_rad) {
  JsonWriter w;
  w.reserve(1536);
  w.beginObject();
  w.key("type").string("state");
  w.key("stamp").fixed(s.stamp_s, 3);

  w.key("orientation").beginObject();
  attitude(w, s.orientation);
  w.endObject();

  w.key("raw_angles").beginObject();
  {
    double roll = NAN, pitch = NAN, yaw = NAN;
    bool ok = s.accel_mps2 && accelRollPitch(*s.accel_mps2, &roll, &pitch);
    if (ok) {
      w.key("rpy_deg").beginArray();
      w.fixed(roll * kRadToDeg, 2).fixed(pitch * kRadToDeg, 2);
      if (s.mag_t && magYaw(*s.mag_t, roll, pitch, declination_rad, &yaw)) w.fixed(yaw * kRadToDeg, 2);
      else w.null();
      w.endArray();
    } else {
      w.key("rpy_deg").null();
    }
  }
  w.endObject();

  w.key("imu").beginObject();
  vec(w, "accel_mps2", s.accel_mps2, 3);
  vec(w, "gyro_rads", s.gyro_rads, 4);
  vecGeneral(w, "mag_t", s.mag_t, 4);
  w.endObject();

  const GpsState& g = s.gps;
  w.key("gps").beginObject();
  w.key("time_utc");
  const std::string t = g.time_utc_s ? formatTimeOfDay(*g.time_utc_s) : std::string();
  if (t.empty()) w.null(); else w.string(t);
  opt(w, "lat_deg", g.lat_deg, 7);
  opt(w, "lon_deg", g.lon_deg, 7);
  opt(w, "alt_msl_m", g.alt_msl_m, 2);
  optInt(w, "sats", g.sats);
  opt(w, "hdop", g.hdop, 2);
  opt(w, "vdop", g.vdop, 2);
  optInt(w, "fix_quality", g.fix_quality);
  optInt(w, "fix_mode", g.fix_mode);
  opt(w, "speed_mps", g.speed_mps, 2);
  opt(w, "course_deg", g.course_deg, 1);
  w.key("status");
  if (g.status.empty()) w.null(); else w.string(g.status);
  w.endObject();

  w.key("track").beginObject();
  vec(w, "gps_enu_m", s.gps_enu_m, 2);
  vec(w, "fused_enu_m", s.fused_enu_m, 2);
  w.endObject();

  w.key("altitude").beginObject();
  opt(w, "baro_m", s.baro_alt_m, 2);
  opt(w, "gps_m", s.gps_alt_m, 2);
  opt(w, "fused_m", s.fused_alt_m, 2);
  w.endObject();

  const BoardEstimateState& b = s.board;
  w.key("board").beginObject();
  attitude(w, b.orientation);
  if (b.raw_rpy_rad) {
    const Vec3& r = *b.raw_rpy_rad;
    vec(w, "raw_rpy_deg", Vec3{r[0] * kRadToDeg, r[1] * kRadToDeg, r[2] * kRadToDeg}, 2);
  } else {
    w.key("raw_rpy_deg").null();
  }
  opt(w, "baro_alt_m", b.baro_alt_m, 2);
  opt(w, "lat_deg", b.lat_deg, 7);
  opt(w, "lon_deg", b.lon_deg, 7);
  opt(w, "alt_m", b.alt_m, 2);
  vec(w, "velocity_enu_mps", b.velocity_enu_mps, 2);
  opt(w, "stamp", b.stamp_s, 3);
  w.endObject();

  w.key("driver").beginObject();
  w.key("counters").beginObject();
  for (const auto& kv : s.driver_counters) {
    w.key(kv.first);
    diagValue(w, kv.second);
  }
  w.endObject();
  w.key("level");
  if (s.have_driver) w.integer(s.driver_level); else w.null();
  w.key("message").string(s.driver_message);
  w.endObject();

  w.key("recording").beginObject();
  w.key("on").boolean(s.recording);
  w.key("file").string(s.recording_file);
  w.endObject();

  w.endObject();
  return w.take();
}

std::string encodeHello(bool allow_commands, int rate_hz) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("hello");
  w.key("allow_commands").boolean(allow_commands);
  w.key("rate_hz").integer(rate_hz);
  w.key("version").integer(kProtocolVersion);
  w.endObject();
  return w.take();
}

std::string encodeConsole(std::string_view source, std::string_view level, std::string_view text, double stamp_s) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("console");
  w.key("source").string(source);
  w.key("level").string(level);
  w.key("text").string(truncateUtf8(text, kMaxTextLength));
  w.key("stamp").fixed(stamp_s, 3);
  w.endObject();
  return w.take();
}

std::string encodeCommandResult(std::string_view frame, bool ok, std::string_view message) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("command_result");
  w.key("frame").string(truncateUtf8(frame, 64));
  w.key("ok").boolean(ok);
  w.key("message").string(truncateUtf8(message, kMaxTextLength));
  w.endObject();
  return w.take();
}

std::string encodeFrame(char code, std::string_view text, double stamp_s) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("frame");
  w.key("code").string(std::string(1, code));
  w.key("text").string(truncateUtf8(text, kMaxTextLength));
  w.key("stamp").fixed(stamp_s, 3);
  w.endObject();
  return w.take();
}

std::string encodeCommandAnswer(std::string_view request, std::string_view text, double stamp_s) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("command_answer");
  w.key("frame").string(truncateUtf8(request, 64));
  w.key("text").string(truncateUtf8(text, kMaxTextLength));
  w.key("stamp").fixed(stamp_s, 3);
  w.endObject();
  return w.take();
}

int answeredRequest(std::string_view payload, int pending_kind) {
  // A D frame's fields are "name:value," pairs: a name at the start or after a comma.
  auto has = [payload](std::string_view name) {
    for (std::size_t at = payload.find(name); at != std::string_view::npos; at = payload.find(name, at + 1))
      if ((at == 0 || payload[at - 1] == ',') && at + name.size() < payload.size() &&
          payload[at + name.size()] == ':')
        return true;
    return false;
  };
  const bool raw = has("ax") || has("gx") || has("mx");
  switch (pending_kind) {
    case 1: return raw ? 1 : 0;
    case 2: return !raw && has("q1") ? 2 : 0;
    case 3: return !raw && (has("x_c") || has("x")) ? 3 : 0;
    default: return 0;
  }
}

std::string encodeRecordResult(bool on, bool ok, std::string_view message, std::string_view file) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("record_result");
  w.key("on").boolean(on);
  w.key("ok").boolean(ok);
  w.key("message").string(truncateUtf8(message, kMaxTextLength));
  w.key("file").string(truncateUtf8(file, kMaxTextLength));
  w.endObject();
  return w.take();
}

std::string encodeError(std::string_view message) {
  JsonWriter w;
  w.beginObject();
  w.key("type").string("error");
  w.key("message").string(truncateUtf8(message, kMaxTextLength));
  w.endObject();
  return w.take();
}

int clampRateHz(double hz) {
  if (!std::isfinite(hz)) return kDefaultRateHz;
  if (hz < kMinRateHz) return kMinRateHz;
  if (hz > kMaxRateHz) return kMaxRateHz;
  return static_cast<int>(std::lround(hz));
}

bool parseClientMessage(std::string_view text, ClientMessage* out, std::string* error) {
  if (text.size() > kMaxClientMessageBytes) {
    *error = "message too large";
    return false;
  }
  FlatObject obj;
  if (!parseFlatObject(text, &obj, error)) return false;
  auto type = obj.find("type");
  if (type == obj.end() || type->second.kind != JsonValue::Kind::kString) {
    *error = "missing \"type\"";
    return false;
  }
  const std::string& t = type->second.text;
  if (t == "rate") {
    auto hz = obj.find("hz");
    if (hz == obj.end() || hz->second.kind != JsonValue::Kind::kNumber) {
      *error = "rate: \"hz\" must be a number";
      return false;
    }
    out->type = ClientMessage::Type::kRate;
    out->rate_hz = clampRateHz(hz->second.number);
    return true;
  }
  if (t == "command") {
    auto f = obj.find("frame");
    if (f == obj.end() || f->second.kind != JsonValue::Kind::kString) {
      *error = "command: \"frame\" must be a string";
      return false;
    }
    if (f->second.text.size() > 64) {
      *error = "command: frame longer than 64 bytes";
      return false;
    }
    out->type = ClientMessage::Type::kCommand;
    out->frame = f->second.text;
    return true;
  }
  if (t == "record") {
    auto on = obj.find("on");
    if (on == obj.end() || on->second.kind != JsonValue::Kind::kBool) {
      *error = "record: \"on\" must be true or false";
      return false;
    }
    out->type = ClientMessage::Type::kRecord;
    out->record_on = on->second.b;
    return true;
  }
  *error = "unknown message type";
  return false;
}

}  // namespace ground_station
