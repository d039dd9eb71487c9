#pragma once
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/material.h"
#include "anamorph/optics/quadric_patch.h"

namespace anamorph::optics {

// One mirror or dielectric body of an installation, in the world frame.
struct OpticalElement {
  std::string name;
  Material material = Material::kMirror;
  double ior = 1.0;  // index of refraction (dielectric only)
  // Traced as this triangle mesh (with unit vertex normals, outward winding)
  // unless `patches` is non-empty; then `mesh` is only its tessellated picture.
  mesh::TriMesh mesh;
  std::vector<QuadricPatch> patches;
  bool closed = false;  // bounds a volume (required for dielectrics)

  bool IsAnalytic() const { return !patches.empty(); }
};

}  // namespace anamorph::optics
