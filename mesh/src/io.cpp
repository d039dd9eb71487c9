#include "anamorph/mesh/io.h"

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <memory>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/obj_reader.h"
#include "anamorph/mesh/ply_reader.h"
#include "anamorph/mesh/stl_reader.h"
#include "anamorph/mesh/validate.h"

namespace anamorph::mesh {
namespace {

std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

void RequireSupportedExtension(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  if (ext != ".ply" && ext != ".obj" && ext != ".stl") {
    throw Error("'" + path.string() + "': unknown mesh format '" + ext + "'; use .ply, .obj or .stl");
  }
}

// Normals are optional: a file with zero-length ones gets none (they are
// recomputed where needed); NaN ones are refused by ValidateMesh.
void NormaliseOrDropNormals(TriMesh* mesh) {
  if (mesh->N.rows() == 0 || !mesh->N.allFinite()) return;
  if ((mesh->N.rowwise().norm().array() == 0.0).any()) {
    mesh->N.resize(0, 3);
    return;
  }
  mesh->N.rowwise().normalize();
}

}  // namespace

TriMesh ParseMesh(std::string_view data, const std::string& extension, const std::string& what) {
  TriMesh mesh;
  if (extension == ".ply") {
    PlyContents ply = ReadPly(data, what);
    if (ply.mesh.NumFaces() == 0 && !ply.unknown_surface_elements.empty()) {
      throw Error(what + " has no 'face' or 'tristrips' element, and its element '" + ply.unknown_surface_elements[0] +
                  "' is not a surface this reader understands; convert the file to triangles (face element)");
    }
    mesh = std::move(ply.mesh);
  } else if (extension == ".stl") {
    mesh = ReadStl(data, what);
  } else if (extension == ".obj") {
    mesh = ReadObj(data, what);
  } else {
    throw Error(what + ": unknown mesh format '" + extension + "'; use .ply, .obj or .stl");
  }
  if (mesh.NumFaces() == 0) {
    throw Error(what + " has " + std::to_string(mesh.NumVertices()) +
                " vertices but no triangles; it looks like a point cloud — give a triangle mesh");
  }
  NormaliseOrDropNormals(&mesh);
  ValidateMesh(mesh, what, {.allow_degenerate_faces = true});
  return mesh;
}

TriMesh LoadMesh(const std::filesystem::path& path) {
  RequireSupportedExtension(path);
  const std::string what = "mesh file '" + path.string() + "'";
  const std::string data = ReadFileBytes(path, what);
  return ParseMesh(data, LowerExtension(path), what);
}

void SaveMesh(const std::filesystem::path& path, const TriMesh& mesh, const SaveOptions& options) {
  RequireSupportedExtension(path);
  ValidateMesh(mesh, "mesh for '" + path.string() + "'", {.allow_degenerate_faces = true});
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh& out = *scene.mMeshes[0];
  out.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  out.mMaterialIndex = 0;
  out.mNumVertices = static_cast<unsigned>(mesh.NumVertices());
  out.mVertices = new aiVector3D[out.mNumVertices];
  if (mesh.HasNormals()) out.mNormals = new aiVector3D[out.mNumVertices];
  if (mesh.HasColors()) out.mColors[0] = new aiColor4D[out.mNumVertices];
  for (unsigned v = 0; v < out.mNumVertices; ++v) {
    const int i = static_cast<int>(v);
    out.mVertices[v] = aiVector3D(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
    if (mesh.HasNormals()) out.mNormals[v] = aiVector3D(mesh.N(i, 0), mesh.N(i, 1), mesh.N(i, 2));
    if (mesh.HasColors()) {
      out.mColors[0][v] = aiColor4D(mesh.C(i, 0) / 255.0f, mesh.C(i, 1) / 255.0f, mesh.C(i, 2) / 255.0f, 1.0f);
    }
  }
  out.mNumFaces = static_cast<unsigned>(mesh.NumFaces());
  out.mFaces = new aiFace[out.mNumFaces];
  for (unsigned f = 0; f < out.mNumFaces; ++f) {
    out.mFaces[f].mNumIndices = 3;
    out.mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) out.mFaces[f].mIndices[k] = static_cast<unsigned>(mesh.F(static_cast<int>(f), k));
  }
  const std::string ext = LowerExtension(path);
  std::string format = ext.substr(1);
  // assimp 5.2's binary PLY exporter declares colours uchar but writes floats
  // (assimp issue 3827), so a coloured PLY is written as ASCII.
  const bool binary = options.binary && !(ext == ".ply" && mesh.HasColors());
  if (binary && (ext == ".ply" || ext == ".stl")) format += "b";
  WriteAtomically(path, [&](const std::filesystem::path& temporary) {
    Assimp::Exporter exporter;
    if (exporter.Export(&scene, format, temporary.string()) != AI_SUCCESS) {
      throw Error("cannot write mesh file '" + path.string() + "': " + exporter.GetErrorString());
    }
  });
}

}  // namespace anamorph::mesh
