#pragma once
// Step 2 of `anamorph fab`: make a mesh a valid solid, cheapest repair first,
// CGAL alpha wrap as the fallback.
#include <string>
#include <vector>

#include "anamorph/fab/validate_solid.h"
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct RepairOptions {
  // Detail tolerance (mm): the alpha wrap's offset is tolerance/3 and its
  // alpha 4 x tolerance, and the result's Hausdorff distance to the input
  // should stay below it (a warning says when not). Default 0.3 mm.
  double tolerance_mm = 0.3;
  // Holes whose border fits in a box of this diagonal are filled (mm);
  // 0 = 10 % of the mesh's bounding-box diagonal. Default 0.
  double max_hole_mm = 0.0;
  // Connected components with less than this fraction of the total area are
  // removed (loose debris). Default 0.001.
  double min_component_fraction = 0.001;
  // Fall back to alpha wrap when the cheap steps leave an invalid solid. Default true.
  bool alpha_wrap = true;
  // Alpha wraps tried, halving alpha and offset while the Hausdorff distance
  // exceeds the tolerance. Default 2.
  int alpha_wrap_attempts = 2;
  void Check() const;
};

struct RepairStep {
  std::string name;    // soup, orient, stitch, degenerate, holes, components, orient_volume, alpha_wrap
  std::string detail;  // what it changed, readable
  double seconds = 0.0;
};

struct RepairSummary {
  std::vector<RepairStep> steps;  // only the steps that ran
  bool alpha_wrapped = false;
  double alpha_mm = 0.0, offset_mm = 0.0;  // of the alpha wrap that was kept
  double alpha_wrap_seconds = 0.0;
  // Hausdorff distance between input and result, the larger of: input
  // samples to the result, and result samples to the input with its small
  // holes patched (a patch's points would otherwise be compared with the
  // hole's rim). 0 when nothing changed.
  // When the surface passed through itself (step 7), the parts inside the
  // solid are removed by design: then the distance is the result's to the
  // input (the result lies on it), and the area removed is counted here.
  double hausdorff_mm = 0.0;
  bool self_intersections_resolved = false;
  double inside_area_removed_mm2 = 0.0;
  std::vector<std::string> warnings;
};

// Returns `input` unchanged when it already is a valid solid. Throws
// anamorph::Error when no valid solid comes out (alpha wrap disabled).
mesh::TriMesh RepairSolid(const mesh::TriMesh& input, const RepairOptions& options, RepairSummary* summary);

}  // namespace anamorph::fab
