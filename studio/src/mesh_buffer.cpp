#include "anamorph/studio/mesh_buffer.h"

#include <cstdint>
#include <cstring>

namespace anamorph::studio {

// x86-64 and the browsers' typed arrays are both little-endian, so the
// values are copied as they are in memory.
std::string EncodeMeshBuffer(const mesh::TriMesh& mesh) {
  const std::uint32_t nv = mesh.NumVertices(), nf = mesh.NumFaces();
  std::string out(12 + 12 * static_cast<size_t>(nv) + 12 * static_cast<size_t>(nf), '\0');
  char* p = out.data();
  std::memcpy(p, "AMSH", 4);
  std::memcpy(p + 4, &nv, 4);
  std::memcpy(p + 8, &nf, 4);
  char* at = p + 12;
  for (std::uint32_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k, at += 4) {
      const float x = static_cast<float>(mesh.V(i, k));
      std::memcpy(at, &x, 4);
    }
  for (std::uint32_t i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k, at += 4) {
      const std::uint32_t x = static_cast<std::uint32_t>(mesh.F(i, k));
      std::memcpy(at, &x, 4);
    }
  return out;
}

}  // namespace anamorph::studio
