#include "anamorph/optics/verify_through_optics.h"

#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/render.h"

namespace anamorph::optics {

VerificationStats VerifyThroughOptics(const SculptResult& result, std::vector<OpticalElement> optics) {
  const Camera camera(result.installation.viewer);
  const OpticsScene scene(std::move(optics));
  const ViewBuffer physical =
      RenderPhysical(scene, MeshScene(result.deformed.mesh), camera, result.installation.trace);
  return Verify(result.target, result.deformed.mesh.F, result.intended, physical, camera);
}

}  // namespace anamorph::optics
