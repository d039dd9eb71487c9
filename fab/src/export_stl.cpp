#include <fstream>

#include "anamorph/fab/export.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"

namespace anamorph::fab {

void WriteStl(const std::filesystem::path& path, const mesh::TriMesh& mesh) {
  mesh::SaveMesh(path, mesh, {.binary = true});
  // Many readers decide ASCII vs binary by the first five bytes.
  std::ifstream in(path, std::ios::binary);
  char head[5] = {0, 0, 0, 0, 0};
  in.read(head, 5);
  if (in.gcount() == 5 && std::string(head, 5) == "solid") {
    throw Error("'" + path.string() + "': the binary STL header starts with \"solid\", which readers take for ASCII STL");
  }
}

}  // namespace anamorph::fab
