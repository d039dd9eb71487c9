#include "anamorph/optics/verify_through_optics.h"

#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"

namespace anamorph::optics {

VerificationStats VerifyThroughOptics(const SculptResult& result, std::vector<OpticalElement> optics, ViewBuffer* physical) {
  const Camera camera(result.installation.viewer);
  const OpticsScene scene(std::move(optics));
  ViewBuffer view = RenderPhysical(scene, MeshScene(result.deformed.mesh), camera, result.installation.trace);
  VerificationStats stats = Verify(result.target, result.deformed.mesh.F, result.intended, view, camera);
  if (physical) *physical = std::move(view);
  return stats;
}

}  // namespace anamorph::optics
