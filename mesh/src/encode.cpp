#include "anamorph/mesh/encode.h"

#include <bit>
#include <cstdint>
#include <cstring>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/validate.h"

namespace anamorph::mesh {

// Written straight into one buffer: assimp's exporter (SaveMesh's path)
// copies the scene and streams value by value, ~100 times slower, which a
// studio preview of 100k vertices felt (50 ms of a 40 ms budget).
static_assert(std::endian::native == std::endian::little, "EncodeBinaryPly copies little-endian values as they are in memory");

std::string EncodeBinaryPly(const TriMesh& mesh, const std::string& what) {
  ValidateMesh(mesh, what, {.allow_degenerate_faces = true});
  const std::size_t nv = static_cast<std::size_t>(mesh.NumVertices()), nf = static_cast<std::size_t>(mesh.NumFaces());
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment anamorph\nelement vertex " + std::to_string(nv) +
                             "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
                             "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string out(header.size() + 12 * nv + 13 * nf, '\0');
  std::memcpy(out.data(), header.data(), header.size());
  char* at = out.data() + header.size();
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k, at += 4) {
      const float x = static_cast<float>(mesh.V(static_cast<Eigen::Index>(v), k));
      std::memcpy(at, &x, 4);
    }
  for (std::size_t f = 0; f < nf; ++f) {
    *at++ = 3;
    for (int k = 0; k < 3; ++k, at += 4) {
      const std::int32_t i = mesh.F(static_cast<Eigen::Index>(f), k);
      std::memcpy(at, &i, 4);
    }
  }
  return out;
}

}  // namespace anamorph::mesh
