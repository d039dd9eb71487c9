#include "anamorph/optics/mesh_scene.h"

#include "embree_util.h"

namespace anamorph::optics {

struct MeshScene::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

MeshScene::MeshScene(const mesh::TriMesh& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->scene = rtcNewScene(embree::Device());
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (mesh.NumFaces() > 0) embree::AttachTriangles(impl_->scene, mesh);
  rtcCommitScene(impl_->scene);
}

MeshScene::~MeshScene() = default;

std::optional<MeshHit> MeshScene::Intersect(const Ray& ray, double t_min, double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = embree::MakeRayHit(ray, t_min, t_max);
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return MeshHit{static_cast<int>(rh.hit.primID), rh.hit.u, rh.hit.v, rh.ray.tfar};
}

}  // namespace anamorph::optics
