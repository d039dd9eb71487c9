#include "anamorph/mesh/validate.h"

#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::mesh {

void ValidateMesh(const TriMesh& mesh, const std::string& what, const ValidateOptions& options) {
  if (mesh.NumVertices() == 0 || mesh.NumFaces() == 0) {
    throw Error(what + ": empty mesh (" + std::to_string(mesh.NumVertices()) + " vertices, " +
                std::to_string(mesh.NumFaces()) + " faces); give a triangle mesh with at least one face");
  }
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    if (!mesh.V.row(v).allFinite()) {
      throw Error(what + ": vertex " + std::to_string(v) +
                  " has a non-finite coordinate (NaN or Inf); repair or remove it in the source file");
    }
  }
  if (mesh.N.rows() != 0 && mesh.N.rows() != mesh.V.rows()) {
    throw Error(what + ": " + std::to_string(mesh.N.rows()) + " normals for " + std::to_string(mesh.V.rows()) +
                " vertices; give one normal per vertex or none");
  }
  if (mesh.N.rows() != 0 && !mesh.N.allFinite()) {
    throw Error(what + ": a vertex normal is NaN or Inf; recompute the normals or drop them");
  }
  if (mesh.C.rows() != 0 && mesh.C.rows() != mesh.V.rows()) {
    throw Error(what + ": " + std::to_string(mesh.C.rows()) + " colours for " + std::to_string(mesh.V.rows()) +
                " vertices; give one colour per vertex or none");
  }
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::RowVector3i face = mesh.F.row(f);
    for (int k = 0; k < 3; ++k) {
      if (face(k) < 0 || face(k) >= mesh.NumVertices()) {
        throw Error(what + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(face(k)) +
                    ", but the mesh has " + std::to_string(mesh.NumVertices()) + " vertices (valid: 0.." +
                    std::to_string(mesh.NumVertices() - 1) + ")");
      }
    }
    if (face(0) == face(1) || face(1) == face(2) || face(0) == face(2)) {
      throw Error(what + ": face " + std::to_string(f) + " repeats a vertex index; remove degenerate faces");
    }
    if (!options.allow_degenerate_faces) {
      const Eigen::Vector3d a = mesh.V.row(face(0)), b = mesh.V.row(face(1)), c = mesh.V.row(face(2));
      if ((b - a).cross(c - a).norm() == 0.0) {
        throw Error(what + ": face " + std::to_string(f) + " has zero area; remove degenerate faces");
      }
    }
  }
}

}  // namespace anamorph::mesh
