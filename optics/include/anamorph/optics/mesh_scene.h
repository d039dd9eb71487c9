#pragma once
// A single triangle mesh (a sculpture) behind an Embree BVH, for camera rays
// and occlusion. Thread-safe for concurrent queries.
#include <memory>
#include <optional>
#include <span>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/ray.h"

namespace anamorph::optics {

struct MeshHit {
  int face = -1;
  double u = 0, v = 0;  // point = (1 - u - v) V[F(face,0)] + u V[F(face,1)] + v V[F(face,2)]
  double t = 0;
};

class MeshScene {
 public:
  explicit MeshScene(const mesh::TriMesh& mesh);
  ~MeshScene();
  MeshScene(const MeshScene&) = delete;
  MeshScene& operator=(const MeshScene&) = delete;

  std::optional<MeshHit> Intersect(const Ray& ray, double t_min, double t_max) const;
  // The nearest hit of every segment of a batch (hits.size() == segments.size()),
  // traced together (packets): the same answers as one Intersect per segment.
  void Intersect(std::span<const RaySegment> segments, std::span<std::optional<MeshHit>> hits) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anamorph::optics
