#pragma once
// The output mirror mesh, generated from the fitted model (not from the
// points): over a round aperture a disk of concentric rings (ring i has 6 i
// vertices), over a rectangle a regular grid; vertex heights and
// unit normals from the model's analytic derivatives, faces wound
// counter-clockwise seen from the reflective (+Z) side, millimetres.
#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/scan/surface_model.h"

namespace anamorph::scan {

struct MirrorMeshOptions {
  double resolution_mm = 2.0;  // ring spacing and edge length, mm
  bool canonical = false;      // true: mirror frame; false: world (first scan's) frame
  void Check() const;
};

mesh::TriMesh MakeMirrorMesh(const SurfaceModel& model, const MirrorMeshOptions& options = {});

}  // namespace anamorph::scan
