#pragma once
// Folds of a deformed sculpture: places where its surface passes through
// itself (the deformation map is not injective there), so no foundry can
// cast it as modelled. Found per face: an edge of one face that crosses the
// inside of another face that shares no vertex with that edge.
#include <string>
#include <utility>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::optics {

struct FoldReport {
  std::vector<int> folded_faces;                   // every face in a crossing, ascending
  std::vector<std::pair<int, int>> crossings;      // (face whose edge crosses, face crossed), ascending
};

// Thread-parallel; one BVH build and three segment queries per face (more
// where a segment passes faces next to its own corners).
FoldReport FindFolds(const mesh::TriMesh& mesh);

// Every folded face as CSV, one row each in ascending order under the header
// "face,other_face,other_faces": the lowest-index face it passes through or
// that passes through it, and how many such faces there are. The header alone
// when there are no folds.
std::string FoldedFacesCsv(const FoldReport& folds);

}  // namespace anamorph::optics
