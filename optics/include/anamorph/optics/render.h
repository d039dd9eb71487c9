#pragma once
// Face-id + barycentric buffers from the eye (paper §3.3: compare face
// indices, not colours): the intended view (target seen directly) and the
// physical view (optics followed, the deformed sculpture as the only object).
#include <cstdint>
#include <vector>

#include "anamorph/optics/camera.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/trace_path.h"

namespace anamorph::optics {

struct ViewBuffer {
  int width = 0, height = 0;
  std::vector<int> face;                   // sculpture face per pixel, -1 = none
  std::vector<float> u, v;                 // barycentric coordinates of the hit
  // Physical view only:
  std::vector<std::uint8_t> via_optics;    // 1 if the pixel's ray met an optical element
  std::vector<std::uint64_t> signature;    // path signature (0 = seen directly)
  std::vector<std::int16_t> entry;         // optical element first met (-1 = none)
  std::vector<std::uint8_t> tir;           // 1 if the path has a total internal reflection
  std::vector<std::uint8_t> max_bounces;   // 1 if the path was given up
  int Index(int x, int y) const { return y * width + x; }
};

ViewBuffer RenderIntended(const MeshScene& target, const Camera& camera);
ViewBuffer RenderPhysical(const OpticsScene& optics, const MeshScene& deformed, const Camera& camera,
                          const TraceOptions& options);

}  // namespace anamorph::optics
