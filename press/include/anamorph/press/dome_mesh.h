#pragma once
// Predicted formed dome surface as a triangle mesh: the spherical cap of the
// bulge model (Hill 1950) over the die opening, pole on +Z at the dome height,
// rim on the z = 0 plane, normals facing +Z (the convex side).
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::press {

struct DomeMeshOptions {
  int rings = 48;      // concentric rings from the pole to the rim
  int segments = 128;  // around the axis
  void Check() const;
};

mesh::TriMesh MakeDomeMesh(double die_radius_mm, double height_mm, const DomeMeshOptions& options = {});

}  // namespace anamorph::press
