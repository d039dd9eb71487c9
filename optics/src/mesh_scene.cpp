#include "anamorph/optics/mesh_scene.h"

#include <vector>

#include "ray_backend.h"

namespace anamorph::optics {

struct MeshScene::Impl {
  // Rebuilt for every evaluation of a new deformation and traced by one
  // render: the build is the larger part, so it is the quick one.
  backend::TriangleBvh bvh{backend::BvhOptions{.robust = false, .fast_build = true}};
};

MeshScene::MeshScene(const mesh::TriMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.NumFaces() > 0) impl_->bvh.Add(mesh);
  impl_->bvh.Commit();
}

MeshScene::~MeshScene() = default;

namespace {

std::optional<MeshHit> ToMeshHit(const backend::TriangleHit& h) {
  if (h.geometry < 0) return std::nullopt;
  return MeshHit{h.face, h.u, h.v, h.t};
}

}  // namespace

std::optional<MeshHit> MeshScene::Intersect(const Ray& ray, double t_min, double t_max) const {
  return ToMeshHit(impl_->bvh.Intersect(RaySegment{ray, t_min, t_max}));
}

void MeshScene::Intersect(std::span<const RaySegment> segments, std::span<std::optional<MeshHit>> hits) const {
  thread_local std::vector<backend::TriangleHit> raw;  // scratch: no allocation per batch
  raw.resize(segments.size());
  impl_->bvh.Intersect(segments, raw);
  for (size_t i = 0; i < raw.size(); ++i) hits[i] = ToMeshHit(raw[i]);
}

}  // namespace anamorph::optics
