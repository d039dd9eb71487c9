#pragma once
// Strict reading of one JSON object of an installation file: every value is
// type- and range-checked, every unknown key is an error naming the known ones.
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <set>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::optics {

class ObjectReader {
 public:
  // `where` is the key path for messages, e.g. "installation.json: optics[1]".
  ObjectReader(const nlohmann::json& object, std::string where);

  bool Has(const std::string& key) const;
  const nlohmann::json& Raw(const std::string& key);  // required
  double Number(const std::string& key);
  double Number(const std::string& key, double fallback);
  int Integer(const std::string& key, int fallback);
  bool Boolean(const std::string& key, bool fallback);
  std::string String(const std::string& key);
  std::string String(const std::string& key, const std::string& fallback);
  Eigen::Vector3d Vector3(const std::string& key);
  Eigen::Vector3d Vector3(const std::string& key, const Eigen::Vector3d& fallback);
  ObjectReader Object(const std::string& key);
  std::string Where(const std::string& key) const { return where_ + "." + key; }
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const;
  // Throws if the object holds a key that was never asked for.
  void Finish() const;

 private:
  const nlohmann::json& object_;
  std::string where_;
  mutable std::set<std::string> known_;
};

}  // namespace anamorph::optics
