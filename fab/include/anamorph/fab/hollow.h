#pragma once
// Step 3 of `anamorph fab`: hollow a solid to a shell of uniform wall thickness.
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct HollowOptions {
  double wall_mm = 4.0;   // wall thickness; 4 mm suits bronze
  double voxel_mm = 0.0;  // voxel size of the signed distance field; 0 = wall/4
  // Cavities smaller than this are dropped (solid there); 0 = (2 x wall)^3.
  double min_cavity_mm3 = 0.0;
  void Check() const;
  double Voxel() const { return voxel_mm > 0.0 ? voxel_mm : wall_mm / 4.0; }
};

struct HollowResult {
  mesh::TriMesh outer;   // the input surface, unchanged
  mesh::TriMesh cavity;  // inner offset surface at -wall, wound inward (towards the void)
  mesh::TriMesh shell;   // outer followed by cavity: the hollow solid
  int cavities = 0;      // connected cavity surfaces kept
  int dropped_cavities = 0;
  double deepest_mm = 0.0;  // largest distance of an interior voxel from the surface (up to wall + 1.5 voxels)
  double voxel_mm = 0.0;
  std::vector<std::string> warnings;
};

// `solid` must be closed (OpenVDB signs the distance field by flood fill, which
// fails silently on open meshes): throws anamorph::Error when it is not, and
// when the wall is thicker than the part allows (the message gives the limit).
HollowResult Hollow(const mesh::TriMesh& solid, const HollowOptions& options);

}  // namespace anamorph::fab
