#include "weld.h"

#include <array>
#include <map>

#include "anamorph/mesh/error.h"

namespace anamorph::mesh {

TriMesh WeldCorners(const std::vector<Eigen::Vector3d>& corners, const std::string& what) {
  // Checked first: a NaN key would break the map's ordering.
  for (std::size_t c = 0; c < corners.size(); ++c) {
    if (!corners[c].allFinite()) {
      throw Error(what + ": triangle " + std::to_string(c / 3) + " corner " + std::to_string(c % 3) +
                  " has a non-finite coordinate (NaN or Inf); repair or remove it in the source file");
    }
  }
  std::map<std::array<double, 3>, int> index_of;
  std::vector<std::array<double, 3>> unique;
  TriMesh out;
  out.F.resize(static_cast<Eigen::Index>(corners.size() / 3), 3);
  for (std::size_t c = 0; c < corners.size() / 3 * 3; ++c) {
    const std::array<double, 3> key = {corners[c].x(), corners[c].y(), corners[c].z()};
    const auto [it, inserted] = index_of.emplace(key, static_cast<int>(unique.size()));
    if (inserted) unique.push_back(key);
    out.F(static_cast<Eigen::Index>(c / 3), static_cast<Eigen::Index>(c % 3)) = it->second;
  }
  out.V.resize(static_cast<Eigen::Index>(unique.size()), 3);
  for (std::size_t v = 0; v < unique.size(); ++v) {
    out.V.row(static_cast<Eigen::Index>(v)) << unique[v][0], unique[v][1], unique[v][2];
  }
  return out;
}

}  // namespace anamorph::mesh
