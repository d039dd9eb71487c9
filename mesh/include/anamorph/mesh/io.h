#pragma once
// Mesh files: PLY (ASCII, binary LE/BE), OBJ, STL (ASCII/binary). Loading
// uses the bounds-checked readers of this module (ply_reader.h, obj_reader.h,
// stl_reader.h), so no file can make it read or allocate past what the file
// holds; saving goes through assimp. PLY and OBJ keep the file's vertex
// order; STL stores corners per face, so its vertices are merged by position.
#include <filesystem>
#include <string>
#include <string_view>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// Throws anamorph::Error naming the file when it is missing, unreadable,
// malformed (see the readers), has no triangles (a point cloud, or a surface
// element the PLY reader does not understand) or fails ValidateMesh (NaN/Inf
// coordinates, indices out of range, repeated corners).
TriMesh LoadMesh(const std::filesystem::path& path);

// LoadMesh on bytes already in memory; `extension` is ".ply", ".obj" or
// ".stl"; `what` starts every message (e.g. "mesh file 'a.ply'").
TriMesh ParseMesh(std::string_view data, const std::string& extension, const std::string& what);

struct SaveOptions {
  bool binary = true;  // PLY and STL; OBJ is always text
};

// Format from the extension (.ply, .obj, .stl). Written to a temporary file
// in the same folder, then renamed into place, so readers never see half a file.
void SaveMesh(const std::filesystem::path& path, const TriMesh& mesh, const SaveOptions& options = {});

}  // namespace anamorph::mesh
