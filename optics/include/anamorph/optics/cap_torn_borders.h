#pragma once
// Closing the deformed sculpture where it tore. A face whose corners took
// different paths (through a lens, past it) or that stretched too far is left
// out, so a closed target comes out open, and a foundry can only close it by
// wrapping, which blurs detail. Every torn border lies where the eye's rays
// graze an optic: on the cone of eye rays through that optic's rim. Each cap
// is triangulated on that cone (in target space, in the polar coordinates
// "direction around the cone, distance from the eye"), so it contains the
// eye's rays, and the eye sees it edge-on: directly for the part seen past the
// optic, and through the optic for the part seen through it, whose cap
// corners sit on the grazing rays. Caps use the border's own vertices only.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::optics {

struct VertexPaths;

struct CapSummary {
  int loops = 0;          // border loops of the torn surface
  int capped_loops = 0;   // closed by a cap
  int cap_faces = 0;      // faces added (appended after the surface's own)
  int first_cap_face = 0; // index of the first cap face in the mesh
  int spikes_removed = 0; // faces of the surface with two edges on the border, removed first
  // Loops left open, and why: their border crosses itself as seen from the
  // eye, or a cap edge would double an edge the surface already has.
  int uncapped_loops = 0;
};

// Appends caps to `deformed` (the target's vertices, a subset of its faces)
// for the border loops of its surface. `target` must be the closed target the
// faces come from (#V x 3 world mm), `paths` its traced paths from `eye`,
// and `optic_centres` the centre of each optical element (world mm), by the
// element index of VertexPaths::entry. Loops whose cap would not make a
// 2-manifold are left open and counted. Faces of the surface with two edges
// on its border (spikes, whose cap would be the face again) are removed first.
CapSummary CapTornBorders(const mesh::TriMesh& target, const VertexPaths& paths, const Eigen::Vector3d& eye,
                          const std::vector<Eigen::Vector3d>& optic_centres, mesh::TriMesh& deformed);

}  // namespace anamorph::optics
