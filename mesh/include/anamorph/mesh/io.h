#pragma once
// Mesh files through assimp: PLY (ASCII/binary), OBJ, STL (ASCII/binary).
// PLY keeps the file's vertex order; STL and OBJ store corners per face, so
// their vertices are merged by position on load.
#include <filesystem>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Throws anamorph::Error naming the file when it is missing, unreadable, has
// no triangles (a point cloud) or fails ValidateMesh.
TriMesh LoadMesh(const std::filesystem::path& path);

struct SaveOptions {
  bool binary = true;  // PLY and STL; OBJ is always text
};

// Format from the extension (.ply, .obj, .stl). Written to a temporary file
// in the same folder, then renamed into place, so readers never see half a file.
void SaveMesh(const std::filesystem::path& path, const TriMesh& mesh, const SaveOptions& options = {});

}  // namespace anamorph::mesh
