#pragma once
// Eigen values in JSON files: a point or direction as [x, y, z], a 4 x 4
// transform as its rows [[r00, r01, r02, r03], ...].
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace anamorph {

inline nlohmann::json ToJson(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

inline nlohmann::json ToJson(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d& m = T.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

}  // namespace anamorph
