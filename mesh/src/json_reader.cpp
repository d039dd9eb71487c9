#include "anamorph/mesh/json_reader.h"

#include <cmath>
#include <utility>

namespace anamorph {

JsonReader::JsonReader(const nlohmann::json& object, std::string where) : object_(object), where_(std::move(where)) {
  if (!object_.is_object()) throw Error(where_ + ": must be an object {...}, not " + std::string(object_.type_name()));
}

bool JsonReader::Has(const std::string& key) const {
  known_.insert(key);
  return object_.contains(key);
}

void JsonReader::Fail(const std::string& key, const std::string& rule) const {
  std::string value = object_.contains(key) ? object_.at(key).dump() : "(missing)";
  if (value.size() > 60) value = value.substr(0, 57) + "...";
  throw Error(Where(key) + " = " + value + ": " + rule);
}

const nlohmann::json& JsonReader::Raw(const std::string& key) {
  if (!Has(key)) throw Error(Where(key) + " is missing: it is required");
  return object_.at(key);
}

double JsonReader::Number(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_number()) Fail(key, "must be a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) Fail(key, "must be finite");
  return x;
}

double JsonReader::Number(const std::string& key, double fallback) { return Has(key) ? Number(key) : fallback; }

std::int64_t JsonReader::WholeNumber(const std::string& key, std::int64_t min, std::int64_t max) {
  const nlohmann::json& j = Raw(key);
  // min <= 0 for every integral type, so an unsigned value only needs max.
  const bool in_range = j.is_number_unsigned()  ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(max)
                        : j.is_number_integer() ? j.get<std::int64_t>() >= min && j.get<std::int64_t>() <= max
                                                : false;
  if (!in_range) Fail(key, "must be a whole number from " + std::to_string(min) + " to " + std::to_string(max));
  return j.get<std::int64_t>();
}

int JsonReader::Integer(const std::string& key, int fallback) {
  int value = fallback;
  Get(key, value);
  return value;
}

bool JsonReader::Boolean(const std::string& key, bool fallback) {
  if (!Has(key)) return fallback;
  const nlohmann::json& j = object_.at(key);
  if (!j.is_boolean()) Fail(key, "must be true or false");
  return j.get<bool>();
}

std::string JsonReader::String(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_string()) Fail(key, "must be a string");
  return j.get<std::string>();
}

std::string JsonReader::String(const std::string& key, const std::string& fallback) { return Has(key) ? String(key) : fallback; }

Eigen::Vector3d JsonReader::Vector3(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_array() || j.size() != 3) Fail(key, "must be an array of three numbers [x, y, z]");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>())) Fail(key, "must hold three finite numbers");
    v[k] = j[k].get<double>();
  }
  return v;
}

Eigen::Vector3d JsonReader::Vector3(const std::string& key, const Eigen::Vector3d& fallback) {
  return Has(key) ? Vector3(key) : fallback;
}

JsonReader JsonReader::Object(const std::string& key) { return JsonReader(Raw(key), Where(key)); }

std::string JsonReader::Known() const {
  std::string list;
  for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
  return list;
}

void JsonReader::Finish() const {
  for (const auto& [key, value] : object_.items())
    if (!known_.count(key)) throw Error(where_ + ": unknown key \"" + key + "\"; known keys here: " + (known_.empty() ? "none" : Known()));
}

namespace internal {

nlohmann::json CheckAgainstDefaults(const nlohmann::json& object, const std::string& where, const nlohmann::json& defaults,
                                    const std::vector<std::string>& ignored) {
  JsonReader r(object, where);
  nlohmann::json given = object;
  for (const std::string& key : ignored) {
    r.Allow(key);
    given.erase(key);
  }
  for (const auto& [key, fallback] : defaults.items()) {
    if (!r.Has(key)) continue;
    const nlohmann::json& value = object.at(key);
    if (fallback.is_number()) {
      if (!value.is_number()) r.Fail(key, "must be a number");
      if (!std::isfinite(value.get<double>())) r.Fail(key, "must be finite");
      // A fractional number converted to a whole-number field is cut (or undefined beyond its range).
      if (!fallback.is_number_float() && value.is_number_float()) r.Fail(key, "must be a whole number");
    } else if (fallback.is_string() && !value.is_string()) {
      r.Fail(key, "must be a string");
    } else if (fallback.is_boolean() && !value.is_boolean()) {
      r.Fail(key, "must be true or false");
    } else if (fallback.is_array() && !value.is_array()) {
      r.Fail(key, "must be an array [...]");
    } else if (fallback.is_object() && !value.is_object()) {
      r.Fail(key, "must be an object {...}");
    }
  }
  r.Finish();
  return given;
}

void CheckRoundTrip(const nlohmann::json& given, const std::string& where, const nlohmann::json& back) {
  for (const auto& [key, value] : given.items())
    if (back.at(key) != value) throw Error(where + "." + key + " = " + value.dump() + ": out of range for this field");
}

}  // namespace internal

}  // namespace anamorph
