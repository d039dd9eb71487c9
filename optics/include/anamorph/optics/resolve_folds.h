#pragma once
// Resolving folds of a deformed sculpture without changing what the design
// eye sees: each vertex may slide along the last ray of its path (the eye
// sees it in the same direction wherever it sits on that ray), so the
// surface around the folds is smoothed along the rays until it no longer
// passes through itself, or as far as that goes.
#include <cstdint>
#include <functional>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/folds.h"

namespace anamorph::optics {

struct FoldResolutionOptions {
  int rounds = 30;            // smoothing rounds, each followed by a new fold search
  int iterations = 3;         // Laplacian steps per round (tried whole, half and a quarter)
  int rings = 2;              // how far around the folded faces vertices may move (edge rings)
  double min_distance_fraction = 0.5;  // a vertex stays at least this share of its own distance from the optic
  void Check() const;
};

struct FoldResolution {
  int folded_faces_before = 0, folded_faces_after = 0;
  int crossings_before = 0, crossings_after = 0;
  int moved_vertices = 0;  // vertices whose place changed
  int rounds = 0;          // rounds kept (a round that does not lower the folded faces, or raises the cost, is undone, and the search stops)
  double cost_before = 0, cost_after = 0;  // the cost function's value (0 without one)
};

// What a round may not make worse, e.g. E of the physical view (a moved part
// may come into sight or hide another): the sculpture with the round's
// vertices -> a cost; lower is better.
using FoldCost = std::function<double(const mesh::TriMesh&)>;

// `deformed` has the target's vertices (#V x 3, world mm) and `paths` their
// traced paths; `fixed` (#V, or empty) marks vertices that must not move
// (placed for both eyes, say). Only vertices whose path reached the optics
// and left them move, each along its last ray and no nearer the optic than
// min_distance_fraction of where it was. `folds` is FindFolds(deformed) on
// entry and is updated. `cost` (may be empty) guards every round.
FoldResolution ResolveFolds(const VertexPaths& paths, const std::vector<std::uint8_t>& fixed,
                            const FoldResolutionOptions& options, const FoldCost& cost, mesh::TriMesh& deformed,
                            FoldReport& folds);

}  // namespace anamorph::optics
