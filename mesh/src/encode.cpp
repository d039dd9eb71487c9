#include "anamorph/mesh/encode.h"

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/validate.h"

namespace anamorph::mesh {

std::string EncodeBinaryPly(const TriMesh& mesh, const std::string& what) {
  ValidateMesh(mesh, what, {.allow_degenerate_faces = true});
  aiScene scene;  // deletes what is put into it
  scene.mRootNode = new aiNode();
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh& out = *scene.mMeshes[0];
  out.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  out.mNumVertices = static_cast<unsigned>(mesh.NumVertices());
  out.mVertices = new aiVector3D[out.mNumVertices];
  for (unsigned v = 0; v < out.mNumVertices; ++v) {
    const int i = static_cast<int>(v);
    out.mVertices[v] = aiVector3D(static_cast<float>(mesh.V(i, 0)), static_cast<float>(mesh.V(i, 1)),
                                  static_cast<float>(mesh.V(i, 2)));
  }
  out.mNumFaces = static_cast<unsigned>(mesh.NumFaces());
  out.mFaces = new aiFace[out.mNumFaces];
  for (unsigned f = 0; f < out.mNumFaces; ++f) {
    out.mFaces[f].mNumIndices = 3;
    out.mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) out.mFaces[f].mIndices[k] = static_cast<unsigned>(mesh.F(static_cast<int>(f), k));
  }
  // The scene is not flagged AI_SCENE_FLAGS_NON_VERBOSE_FORMAT, so the exporter
  // neither splits nor merges vertices: the file keeps the mesh's indices.
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(&scene, "plyb");
  if (blob == nullptr) throw Error(what + ": assimp cannot write it as PLY: " + exporter.GetErrorString());
  return std::string(static_cast<const char*>(blob->data), blob->size);
}

}  // namespace anamorph::mesh
