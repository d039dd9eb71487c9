#pragma once
// Indexed triangle mesh shared by every module (libigl conventions).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace anamorph::mesh {

using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;     // #V x 3, mm
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;           // #F x 3, counter-clockwise = outward
using Colors = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor>; // #V x 3, sRGB

struct TriMesh {
  Vertices V;
  Faces F;
  Vertices N;  // optional per-vertex unit normals: empty or #V x 3
  Colors C;    // optional per-vertex colours: empty or #V x 3

  int NumVertices() const { return static_cast<int>(V.rows()); }
  int NumFaces() const { return static_cast<int>(F.rows()); }
  bool HasNormals() const { return N.rows() == V.rows() && V.rows() > 0; }
  bool HasColors() const { return C.rows() == V.rows() && V.rows() > 0; }
};

}  // namespace anamorph::mesh
