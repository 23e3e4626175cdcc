// Calibration of raw counts into SI, and its loading (see calibration.h).
#include "imu_board_driver/calibration.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace imu_board {
namespace {

// Relative threshold under which a soft-iron matrix counts as singular.
constexpr double kMinSoftIronDeterminant = 1e-9;

double determinant3(const double m[9]) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

std::string formatNumber(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

struct SensorKeys {
  const char* sensor;
  const char* scale_key;
  SensorCalibration BoardCalibration::*member;
};
const SensorKeys kSensors[] = {
    {"accel", "scale_mps2_per_count", &BoardCalibration::accel},
    {"gyro", "scale_radps_per_count", &BoardCalibration::gyro},
    {"mag", "scale_tesla_per_count", &BoardCalibration::mag},
};

}  // namespace

void AxisMap::apply(const double in[3], double out[3]) const {
  const double a = in[index[0]], b = in[index[1]], c = in[index[2]];
  out[0] = sign[0] * a;
  out[1] = sign[1] * b;
  out[2] = sign[2] * c;
}

bool AxisMap::parse(const std::vector<std::string>& names, std::string& error) {
  if (names.size() != 3) {
    error = "expected 3 axis names like [x, -y, -z], got " + std::to_string(names.size());
    return false;
  }
  AxisMap parsed;
  bool used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    std::string s = names[i];
    int sign = 1;
    if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
      sign = s[0] == '-' ? -1 : 1;
      s.erase(0, 1);
    }
    if (s.size() != 1 || std::tolower(static_cast<unsigned char>(s[0])) < 'x' ||
        std::tolower(static_cast<unsigned char>(s[0])) > 'z') {
      error = "axis name \"" + names[i] + "\" is not one of x, y, z with an optional sign";
      return false;
    }
    const int axis = std::tolower(static_cast<unsigned char>(s[0])) - 'x';
    if (used[axis]) {
      error = "axis " + std::string(1, static_cast<char>('x' + axis)) +
              " appears twice: axes must be a signed permutation of x, y, z";
      return false;
    }
    used[axis] = true;
    parsed.index[i] = axis;
    parsed.sign[i] = sign;
  }
  *this = parsed;
  return true;
}

std::vector<std::string> AxisMap::names() const {
  std::vector<std::string> out;
  for (int i = 0; i < 3; ++i) {
    std::string s = sign[i] < 0 ? "-" : "";
    s += static_cast<char>('x' + index[i]);
    out.push_back(s);
  }
  return out;
}

void SensorCalibration::apply(const double raw[3], double si[3]) const {
  double g[3];
  for (int i = 0; i < 3; ++i) g[i] = gain[i] * (raw[i] - offset_counts[i]);
  double v[3];
  for (int r = 0; r < 3; ++r) {
    v[r] = scale * (soft_iron[3 * r] * g[0] + soft_iron[3 * r + 1] * g[1] + soft_iron[3 * r + 2] * g[2]);
  }
  axes.apply(v, si);
}

BoardCalibration::BoardCalibration() {
  accel.scale = kAccelScaleMps2PerCount;
  gyro.scale = kGyroScaleRadpsPerCount;
  mag.scale = kMagScaleTeslaPerCount;
}

double BoardCalibration::compensatePressurePa(double p_pa, double t_degc) const {
  return p_pa - baro_temperature_coefficient_pa_per_degc * (t_degc - baro_reference_temperature_degc);
}

const std::vector<CalibrationKey>& calibrationKeys() {
  static const std::vector<CalibrationKey> keys = [] {
    std::vector<CalibrationKey> k;
    static std::vector<std::string> storage;  // keeps the c_str()s alive
    storage.reserve(32);
    for (const SensorKeys& s : kSensors) {
      const std::string base = std::string(s.sensor) + "/";
      storage.push_back(base + s.scale_key);
      storage.push_back(base + "offset_counts");
      storage.push_back(base + "gain");
      storage.push_back(base + "soft_iron");
      storage.push_back(base + "axes");
    }
    storage.push_back("baro/temperature_coefficient_pa_per_degc");
    storage.push_back("baro/reference_temperature_degc");
    const int counts[5] = {1, 3, 3, 9, 3};
    size_t i = 0;
    for (size_t s = 0; s < 3; ++s) {
      for (int j = 0; j < 5; ++j, ++i) k.push_back({storage[i].c_str(), counts[j], j == 4});
    }
    k.push_back({storage[i++].c_str(), 1, false});
    k.push_back({storage[i++].c_str(), 1, false});
    return k;
  }();
  return keys;
}

bool loadCalibrationFromValues(const CalibrationValues& values, BoardCalibration& calibration,
                               std::string& error) {
  const auto& keys = calibrationKeys();
  const auto find = [&keys](const std::string& name) -> const CalibrationKey* {
    for (const auto& k : keys) {
      if (name == k.key) return &k;
    }
    return nullptr;
  };
  // Every key first: known, right kind, right length, finite.
  for (const auto& [name, numbers] : values.numbers) {
    const CalibrationKey* k = find(name);
    if (k == nullptr || k->words) {
      error = "calibration/" + name +
              (k ? std::string(": expects a list of axis names, not numbers") : std::string(": unknown key"));
      return false;
    }
    if (static_cast<int>(numbers.size()) != k->count) {
      error = "calibration/" + name + ": expected " + std::to_string(k->count) +
              (k->count == 1 ? " number" : " numbers") + ", got " + std::to_string(numbers.size());
      return false;
    }
    for (size_t i = 0; i < numbers.size(); ++i) {
      if (!std::isfinite(numbers[i])) {
        error = "calibration/" + name + ": value " + std::to_string(i) + " is not finite (" +
                formatNumber(numbers[i]) + ")";
        return false;
      }
    }
  }
  for (const auto& [name, words] : values.words) {
    const CalibrationKey* k = find(name);
    if (k == nullptr || !k->words) {
      error = "calibration/" + name +
              (k ? std::string(": expects numbers, not names") : std::string(": unknown key"));
      return false;
    }
  }

  BoardCalibration result = calibration;
  for (const SensorKeys& s : kSensors) {
    SensorCalibration& cal = result.*(s.member);
    const std::string base = std::string(s.sensor) + "/";
    if (auto it = values.numbers.find(base + s.scale_key); it != values.numbers.end()) {
      if (it->second[0] == 0.0) {
        error = "calibration/" + it->first + ": scale must not be zero";
        return false;
      }
      cal.scale = it->second[0];
    }
    if (auto it = values.numbers.find(base + "offset_counts"); it != values.numbers.end()) {
      for (int i = 0; i < 3; ++i) cal.offset_counts[i] = it->second[i];
    }
    if (auto it = values.numbers.find(base + "gain"); it != values.numbers.end()) {
      for (int i = 0; i < 3; ++i) {
        if (it->second[i] == 0.0) {
          error = "calibration/" + it->first + ": gain " + std::to_string(i) + " must not be zero";
          return false;
        }
        cal.gain[i] = it->second[i];
      }
    }
    if (auto it = values.numbers.find(base + "soft_iron"); it != values.numbers.end()) {
      double m[9];
      double norm = 0;
      for (int i = 0; i < 9; ++i) {
        m[i] = it->second[i];
        norm = std::max(norm, std::fabs(m[i]));
      }
      const double det = determinant3(m);
      if (norm == 0.0 || std::fabs(det) < kMinSoftIronDeterminant * norm * norm * norm) {
        error = "calibration/" + it->first + ": matrix is singular (determinant " +
                formatNumber(det) + ")";
        return false;
      }
      for (int i = 0; i < 9; ++i) cal.soft_iron[i] = m[i];
    }
    if (auto it = values.words.find(base + "axes"); it != values.words.end()) {
      std::string why;
      if (!cal.axes.parse(it->second, why)) {
        error = "calibration/" + it->first + ": " + why;
        return false;
      }
    }
  }
  if (auto it = values.numbers.find("baro/temperature_coefficient_pa_per_degc");
      it != values.numbers.end()) {
    result.baro_temperature_coefficient_pa_per_degc = it->second[0];
  }
  if (auto it = values.numbers.find("baro/reference_temperature_degc"); it != values.numbers.end()) {
    result.baro_reference_temperature_degc = it->second[0];
  }
  // Finite values can still overflow together (scale 1e308 times a count): the driver
  // would publish infinities. The maps are affine, so check them where they are largest:
  // the corners of the 16-bit sensors' raw range, and the BMP085's -40..85 degC.
  for (const SensorKeys& s : kSensors) {
    const SensorCalibration& cal = result.*(s.member);
    for (int corner = 0; corner < 8; ++corner) {
      const double raw[3] = {(corner & 1) ? 32767.0 : -32768.0, (corner & 2) ? 32767.0 : -32768.0,
                             (corner & 4) ? 32767.0 : -32768.0};
      double si[3];
      cal.apply(raw, si);
      if (!std::isfinite(si[0]) || !std::isfinite(si[1]) || !std::isfinite(si[2])) {
        error = std::string("calibration/") + s.sensor +
                ": values too large, raw counts within -32768..32767 give non-finite output";
        return false;
      }
    }
  }
  for (double t_degc : {-40.0, 85.0}) {
    if (!std::isfinite(result.compensatePressurePa(110000.0, t_degc))) {
      error = "calibration/baro: values too large, the compensated pressure is not finite";
      return false;
    }
  }
  calibration = result;
  return true;
}

namespace {

// Converts the "calibration:" node into the key map, with messages naming the key.
bool valuesFromYaml(const YAML::Node& root, CalibrationValues& values, std::string& error) {
  if (!root || !root.IsMap()) {
    error = "calibration YAML: the document must be a mapping with a \"calibration\" key";
    return false;
  }
  const YAML::Node cal = root["calibration"];
  if (!cal) {
    error = "calibration YAML: no \"calibration\" key at the top level";
    return false;
  }
  if (cal.IsNull()) return true;  // "calibration:" alone: all defaults
  if (!cal.IsMap()) {
    error = "calibration: must be a mapping of accel, gyro, mag, baro";
    return false;
  }
  for (const auto& sensor : cal) {
    const std::string sensor_name = sensor.first.as<std::string>();
    if (sensor_name != "accel" && sensor_name != "gyro" && sensor_name != "mag" &&
        sensor_name != "baro") {
      error = "calibration/" + sensor_name + ": unknown sensor (expected accel, gyro, mag, baro)";
      return false;
    }
    if (sensor.second.IsNull()) continue;
    if (!sensor.second.IsMap()) {
      error = "calibration/" + sensor_name + ": must be a mapping";
      return false;
    }
    for (const auto& entry : sensor.second) {
      const std::string key = sensor_name + "/" + entry.first.as<std::string>();
      const YAML::Node& v = entry.second;
      const bool is_axes = entry.first.as<std::string>() == "axes";
      std::vector<YAML::Node> items;
      if (v.IsSequence()) {
        for (const auto& item : v) items.push_back(item);
      } else if (v.IsScalar()) {
        items.push_back(v);
      } else {
        error = "calibration/" + key + ": expected a number or a list";
        return false;
      }
      if (is_axes) {
        std::vector<std::string> words;
        for (const auto& item : items) {
          if (!item.IsScalar()) {
            error = "calibration/" + key + ": axis names must be plain strings";
            return false;
          }
          words.push_back(item.as<std::string>());
        }
        values.words[key] = words;
      } else {
        std::vector<double> numbers;
        for (size_t i = 0; i < items.size(); ++i) {
          double d;
          if (!items[i].IsScalar() || !YAML::convert<double>::decode(items[i], d)) {
            error = "calibration/" + key + ": element " + std::to_string(i) +
                    " is not a number";
            return false;
          }
          numbers.push_back(d);
        }
        values.numbers[key] = numbers;
      }
    }
  }
  return true;
}

bool loadFromNode(const YAML::Node& root, BoardCalibration& calibration, std::string& error) {
  CalibrationValues values;
  if (!valuesFromYaml(root, values, error)) return false;
  return loadCalibrationFromValues(values, calibration, error);
}

}  // namespace

bool loadCalibrationFromYaml(const std::string& path, BoardCalibration& calibration,
                             std::string& error) {
  try {
    if (!loadFromNode(YAML::LoadFile(path), calibration, error)) {
      error = path + ": " + error;
      return false;
    }
    return true;
  } catch (const YAML::BadFile&) {
    error = "cannot read calibration file " + path;
  } catch (const YAML::Exception& e) {
    error = path + ": " + e.what();
  }
  return false;
}

bool loadCalibrationFromYamlString(const std::string& text, BoardCalibration& calibration,
                                   std::string& error) {
  try {
    return loadFromNode(YAML::Load(text), calibration, error);
  } catch (const YAML::Exception& e) {
    error = std::string("calibration YAML: ") + e.what();
    return false;
  }
}

}  // namespace imu_board
