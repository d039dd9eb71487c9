#include "anamorph/mesh/io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <memory>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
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

TriMesh FromScene(const aiScene& scene) {
  int vertex_count = 0, face_count = 0;
  bool normals = true, colors = true;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    if (!(mesh.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    vertex_count += static_cast<int>(mesh.mNumVertices);
    face_count += static_cast<int>(mesh.mNumFaces);
    normals = normals && mesh.HasNormals();
    colors = colors && mesh.HasVertexColors(0);
  }
  TriMesh out;
  out.V.resize(vertex_count, 3);
  out.F.resize(face_count, 3);
  if (normals) out.N.resize(vertex_count, 3);
  if (colors) out.C.resize(vertex_count, 3);
  int v0 = 0, f = 0;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    if (!(mesh.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      out.V.row(v0 + static_cast<int>(v)) << p.x, p.y, p.z;
      if (normals) {
        const aiVector3D& n = mesh.mNormals[v];
        out.N.row(v0 + static_cast<int>(v)) << n.x, n.y, n.z;
      }
      if (colors) {
        const aiColor4D& c = mesh.mColors[0][v];
        auto byte = [](float x) { return static_cast<std::uint8_t>(std::clamp(x, 0.0f, 1.0f) * 255.0f + 0.5f); };
        out.C.row(v0 + static_cast<int>(v)) << byte(c.r), byte(c.g), byte(c.b);
      }
    }
    for (unsigned i = 0; i < mesh.mNumFaces; ++i) {
      const aiFace& face = mesh.mFaces[i];
      if (face.mNumIndices != 3) continue;  // points and lines of a mixed file
      out.F.row(f++) << v0 + static_cast<int>(face.mIndices[0]), v0 + static_cast<int>(face.mIndices[1]),
          v0 + static_cast<int>(face.mIndices[2]);
    }
    v0 += static_cast<int>(mesh.mNumVertices);
  }
  out.F.conservativeResize(f, 3);
  if (normals) out.N.rowwise().normalize();
  return out;
}

}  // namespace

TriMesh LoadMesh(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw Error("mesh file '" + path.string() + "' does not exist; check the path (relative paths start at the file that names it)");
  }
  RequireSupportedExtension(path);
  if (std::filesystem::file_size(path) == 0) throw Error("mesh file '" + path.string() + "' is empty");
  const std::string ext = LowerExtension(path);
  unsigned flags = aiProcess_Triangulate;
  // STL and OBJ store their corners per face: merge them into shared vertices.
  if (ext != ".ply") flags |= aiProcess_JoinIdenticalVertices;
  // STL normals are per face, so they would keep the corners apart.
  if (ext == ".stl") flags |= aiProcess_DropNormals;
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, 0);
  const aiScene* scene = importer.ReadFile(path.string(), flags);
  if (scene == nullptr) {
    throw Error("cannot read mesh file '" + path.string() + "': " + importer.GetErrorString());
  }
  TriMesh mesh = FromScene(*scene);
  if (mesh.NumFaces() == 0) {
    throw Error("mesh file '" + path.string() + "' has " + std::to_string(mesh.NumVertices()) +
                " vertices but no triangles; it looks like a point cloud — give a triangle mesh");
  }
  ValidateMesh(mesh, "mesh file '" + path.string() + "'", {.allow_degenerate_faces = true});
  return mesh;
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
