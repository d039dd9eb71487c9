#include "anamorph/mesh/obj_reader.h"

#include <array>
#include <vector>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"

namespace anamorph::mesh {
namespace {

// An OBJ index (1-based, or negative from the end) into `count` items; -1 if bad.
int Resolve(std::string_view text, std::size_t count) {
  std::int64_t i = 0;
  if (!ParseInteger(text, -std::int64_t{INT32_MAX}, INT32_MAX, &i) || i == 0) return -1;
  const std::int64_t index = i > 0 ? i - 1 : static_cast<std::int64_t>(count) + i;
  return index >= 0 && index < static_cast<std::int64_t>(count) ? static_cast<int>(index) : -1;
}

}  // namespace

TriMesh ReadObj(std::string_view data, const std::string& what) {
  ByteReader reader(data, what);
  std::vector<Eigen::Vector3d> positions, normals;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> normal_of;  // per vertex, -1 if no corner named one
  bool every_corner_has_normal = true;
  std::string_view line;
  int line_no = 0;
  while (reader.Line(&line)) {
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const std::vector<std::string_view> w = Words(line);
    if (w.empty()) continue;
    const std::string at = what + " line " + std::to_string(line_no);
    if (w[0] == "v" || w[0] == "vn") {
      if (w.size() < 4) throw Error(at + ": '" + std::string(w[0]) + "' needs 3 numbers");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        if (!ParseDouble(w[1 + k], &p[k])) {
          throw Error(at + ": '" + std::string(w[1 + k].substr(0, 40)) + "' is not a number");
        }
      }
      (w[0] == "v" ? positions : normals).push_back(p);
    } else if (w[0] == "f") {
      if (w.size() < 4) {
        throw Error(at + ": a face with " + std::to_string(w.size() - 1) + " corners; a face needs at least 3");
      }
      normal_of.resize(positions.size(), -1);
      std::vector<int> corners;
      for (std::size_t c = 1; c < w.size(); ++c) {
        const std::string_view corner = w[c];
        const std::size_t slash = corner.find('/');
        const int v = Resolve(corner.substr(0, slash), positions.size());
        if (v < 0) {
          throw Error(at + ": face corner '" + std::string(corner.substr(0, 40)) + "' refers to no vertex (" +
                      std::to_string(positions.size()) + " vertices so far, numbered from 1)");
        }
        int n = -1;
        if (slash != std::string_view::npos) {
          const std::size_t second = corner.find('/', slash + 1);
          if (second != std::string_view::npos && second + 1 < corner.size()) {
            n = Resolve(corner.substr(second + 1), normals.size());
            if (n < 0) {
              throw Error(at + ": face corner '" + std::string(corner.substr(0, 40)) + "' refers to no normal (" +
                          std::to_string(normals.size()) + " normals so far)");
            }
          }
        }
        if (n < 0) every_corner_has_normal = false;
        else normal_of[v] = n;
        corners.push_back(v);
      }
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) triangles.push_back({corners[0], corners[k], corners[k + 1]});
    }
  }
  TriMesh out;
  out.V.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t v = 0; v < positions.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = positions[v].transpose();
  out.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    out.F.row(static_cast<Eigen::Index>(t)) << triangles[t][0], triangles[t][1], triangles[t][2];
  }
  normal_of.resize(positions.size(), -1);
  if (every_corner_has_normal && !triangles.empty()) {
    out.N = Vertices::Zero(out.V.rows(), 3);
    for (std::size_t v = 0; v < positions.size(); ++v) {
      if (normal_of[v] >= 0) out.N.row(static_cast<Eigen::Index>(v)) = normals[normal_of[v]].transpose();
    }
  }
  return out;
}

}  // namespace anamorph::mesh
