#pragma once
// Strict reading of one JSON object of a configuration file or request: every
// value is type- and range-checked, and a key that was never asked for is an
// error naming the known ones. Messages read "where.key = value: rule".
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "anamorph/mesh/error.h"

namespace anamorph {

class JsonReader {
 public:
  // `where` names the object in messages, e.g. "installation.json.optics[1]".
  // Throws unless `object` is a JSON object.
  JsonReader(const nlohmann::json& object, std::string where);

  bool Has(const std::string& key) const;  // marks the key as known
  // Marks a key as known without reading it (e.g. "comment").
  void Allow(const std::string& key) const { known_.insert(key); }

  const nlohmann::json& Raw(const std::string& key);  // required
  double Number(const std::string& key);              // required, finite
  double Number(const std::string& key, double fallback);
  int Integer(const std::string& key, int fallback);
  bool Boolean(const std::string& key, bool fallback);
  std::string String(const std::string& key);
  std::string String(const std::string& key, const std::string& fallback);
  Eigen::Vector3d Vector3(const std::string& key);  // [x, y, z]
  Eigen::Vector3d Vector3(const std::string& key, const Eigen::Vector3d& fallback);
  JsonReader Object(const std::string& key);  // required

  // An optional value: `out` keeps its value when the key is missing. Numbers
  // must be finite; whole numbers must fit T (a fractional or out-of-range
  // value would convert silently).
  template <typename T>
  void Get(const std::string& key, T& out);

  std::string Where(const std::string& key) const { return where_ + "." + key; }
  const std::string& where() const { return where_; }
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const;
  std::string Known() const;  // the keys asked for so far, comma separated
  // Throws if the object holds a key that was never asked for.
  void Finish() const;

 private:
  std::int64_t WholeNumber(const std::string& key, std::int64_t min, std::int64_t max);

  const nlohmann::json& object_;
  std::string where_;
  mutable std::set<std::string> known_;
};

template <typename T>
void JsonReader::Get(const std::string& key, T& out) {
  if (!Has(key)) return;
  if constexpr (std::is_same_v<T, bool>) {
    out = Boolean(key, out);
  } else if constexpr (std::is_integral_v<T>) {
    constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
    const std::int64_t max =
        std::cmp_greater(std::numeric_limits<T>::max(), kMax) ? kMax : static_cast<std::int64_t>(std::numeric_limits<T>::max());
    out = static_cast<T>(WholeNumber(key, static_cast<std::int64_t>(std::numeric_limits<T>::min()), max));
  } else if constexpr (std::is_floating_point_v<T>) {
    out = static_cast<T>(Number(key));
  } else if constexpr (std::is_same_v<T, std::string>) {
    out = String(key);
  } else {
    try {
      out = object_.at(key).template get<T>();
    } catch (const nlohmann::json::exception& e) {
      Fail(key, std::string("wrong type (") + e.what() + ")");
    }
  }
}

namespace internal {
// ReadJsonObject's checks before and after the conversion (one definition
// for every T). CheckAgainstDefaults returns `object` without the ignored keys.
nlohmann::json CheckAgainstDefaults(const nlohmann::json& object, const std::string& where, const nlohmann::json& defaults,
                                    const std::vector<std::string>& ignored);
void CheckRoundTrip(const nlohmann::json& given, const std::string& where, const nlohmann::json& back);
}  // namespace internal

// Reads `object` into `out` through the from_json of T that nlohmann's
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT defines (a missing key
// keeps T's default), strictly: a key T does not have is an error naming
// those it has, a value must be of the kind of its default (a number, a
// string, true or false, an array, an object), and it must survive the round
// trip (a number out of range for a whole-number field would wrap). Keys in
// `ignored` are passed over.
template <typename T>
void ReadJsonObject(const nlohmann::json& object, const std::string& where, T& out,
                    const std::vector<std::string>& ignored = {"comment"}) {
  const nlohmann::json given = internal::CheckAgainstDefaults(object, where, nlohmann::json(T{}), ignored);
  try {
    given.get_to(out);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": " + e.what());
  }
  internal::CheckRoundTrip(given, where, nlohmann::json(out));
}

}  // namespace anamorph
