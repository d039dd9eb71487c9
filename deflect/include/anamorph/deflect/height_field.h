#pragma once
// A mirror mesh seen as a height field z = h(x, y) over the xy plane: exact
// point location (which triangle, barycentrics) through a uniform grid of
// buckets, the interpolated vertex normal there, and exact ray intersection.
// Deflectometry's mirrors (domes, saddles) are height fields in their fixture
// frame; a mesh that folds over itself is rejected.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::deflect {

struct SurfacePoint {
  int face = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  double z = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // interpolated vertex normal, unit
};

class HeightField {
 public:
  // Uses the mesh's normals when present, else area-weighted vertex normals.
  // Throws anamorph::Error when a face is vertical or faces -Z (not a height
  // field with its reflective side up).
  explicit HeightField(const mesh::TriMesh& mesh);

  std::optional<SurfacePoint> At(double x, double y) const;
  // First crossing of the ray origin + t direction (t > 0) with the surface,
  // found by marching in `step_mm` xy steps and refining inside the triangle
  // (exact for the piecewise-planar mesh). `offset` adds a smooth height
  // correction dz(x, y) to the mesh (nullptr: none).
  std::optional<Eigen::Vector3d> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                           const std::function<double(double, double)>* offset = nullptr) const;

  const mesh::TriMesh& Mesh() const { return mesh_; }
  double MinZ() const { return min_z_; }
  double MaxZ() const { return max_z_; }

 private:
  mesh::TriMesh mesh_;
  Eigen::Vector2d lo_, hi_;
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  double min_z_ = 0, max_z_ = 0, step_ = 1;
  std::vector<std::vector<int>> buckets_;
};

}  // namespace anamorph::deflect
