// The PLY mesh reader through ParseMesh (reader, then ValidateMesh).
#include <cstdint>
#include <string_view>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    anamorph::mesh::ParseMesh(std::string_view(reinterpret_cast<const char*>(data), size), ".ply", "mesh file 'fuzz.ply'");
  } catch (const anamorph::Error&) {
  }
  return 0;
}
