#pragma once
// A point or direction in a JSON file: [x, y, z].
#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace anamorph {

inline nlohmann::json ToJson(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace anamorph
