#pragma once
// Step 5 of `anamorph fab`: files a foundry or printer accepts, written atomically.
#include <filesystem>
#include <string>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

// Binary STL in millimetres (through anamorph::mesh / assimp): 80-byte header,
// triangle count, 50 bytes per triangle. Throws anamorph::Error when the
// written header would start with "solid" (readers then take it for ASCII).
void WriteStl(const std::filesystem::path& path, const mesh::TriMesh& mesh);

// 3MF with unit millimetre and one mesh object named `name` (lib3mf 1.8).
void Write3mf(const std::filesystem::path& path, const mesh::TriMesh& mesh, const std::string& name = "casting");

// Reads every mesh object of a 3MF file into one mesh (coordinates in the
// file's unit, which Write3mf sets to millimetre).
mesh::TriMesh Read3mf(const std::filesystem::path& path);

}  // namespace anamorph::fab
