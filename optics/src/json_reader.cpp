#include "json_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace anamorph::optics {

ObjectReader::ObjectReader(const nlohmann::json& object, std::string where) : object_(object), where_(std::move(where)) {
  if (!object_.is_object()) throw Error(where_ + ": must be an object {...}, not " + std::string(object_.type_name()));
}

bool ObjectReader::Has(const std::string& key) const {
  known_.insert(key);
  return object_.contains(key);
}

void ObjectReader::Fail(const std::string& key, const std::string& rule) const {
  std::string value = object_.contains(key) ? object_.at(key).dump() : "(missing)";
  if (value.size() > 60) value = value.substr(0, 57) + "...";
  throw Error(Where(key) + " = " + value + ": " + rule);
}

const nlohmann::json& ObjectReader::Raw(const std::string& key) {
  if (!Has(key)) throw Error(Where(key) + " is missing: it is required");
  return object_.at(key);
}

double ObjectReader::Number(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_number()) Fail(key, "must be a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) Fail(key, "must be finite");
  return x;
}

double ObjectReader::Number(const std::string& key, double fallback) { return Has(key) ? Number(key) : fallback; }

int ObjectReader::Integer(const std::string& key, int fallback) {
  if (!Has(key)) return fallback;
  const nlohmann::json& j = object_.at(key);
  // A whole number beyond int would wrap silently on conversion.
  const bool in_range = j.is_number_unsigned() ? std::cmp_less_equal(j.get<std::uint64_t>(), std::numeric_limits<int>::max())
                                               : j.is_number_integer() && std::in_range<int>(j.get<std::int64_t>());
  if (!in_range) Fail(key, "must be a whole number from " + std::to_string(std::numeric_limits<int>::min()) + " to " +
                               std::to_string(std::numeric_limits<int>::max()));
  return j.get<int>();
}

bool ObjectReader::Boolean(const std::string& key, bool fallback) {
  if (!Has(key)) return fallback;
  const nlohmann::json& j = object_.at(key);
  if (!j.is_boolean()) Fail(key, "must be true or false");
  return j.get<bool>();
}

std::string ObjectReader::String(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_string()) Fail(key, "must be a string");
  return j.get<std::string>();
}

std::string ObjectReader::String(const std::string& key, const std::string& fallback) {
  return Has(key) ? String(key) : fallback;
}

Eigen::Vector3d ObjectReader::Vector3(const std::string& key) {
  const nlohmann::json& j = Raw(key);
  if (!j.is_array() || j.size() != 3) Fail(key, "must be an array of three numbers [x, y, z]");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>())) Fail(key, "must hold three finite numbers");
    v[k] = j[k].get<double>();
  }
  return v;
}

Eigen::Vector3d ObjectReader::Vector3(const std::string& key, const Eigen::Vector3d& fallback) {
  return Has(key) ? Vector3(key) : fallback;
}

ObjectReader ObjectReader::Object(const std::string& key) { return ObjectReader(Raw(key), Where(key)); }

void ObjectReader::Finish() const {
  for (const auto& [key, value] : object_.items()) {
    if (known_.count(key)) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    throw Error(where_ + ": unknown key \"" + key + "\"; known keys here: " + list);
  }
}

}  // namespace anamorph::optics
