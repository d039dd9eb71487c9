// Resolving folds by sliding vertices along their rays: the design eye sees
// every vertex where it did, and the surface no longer passes through itself.
#include "anamorph/optics/resolve_folds.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"

#include "error_message.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

constexpr int kSide = 9;  // vertices per side of each sheet

// Two flat sheets seen along +z (every ray parallel, from z = 0): A at
// z = 10, B at z = 12, and A's middle vertex pushed out along its ray to
// z = 15, so A's spike passes through B.
struct TwoSheets {
  mesh::TriMesh mesh;
  VertexPaths paths;
  int spike = 0;
};

TwoSheets SpikeThroughASheet() {
  TwoSheets s;
  const int n = kSide * kSide;
  s.mesh.V.resize(2 * n, 3);
  s.mesh.F.resize(2 * 2 * (kSide - 1) * (kSide - 1), 3);
  int f = 0;
  for (int sheet = 0; sheet < 2; ++sheet) {
    for (int j = 0; j < kSide; ++j) {
      // B is offset in x and y, so no vertex of one lies on a ray of the other's.
      for (int i = 0; i < kSide; ++i) {
        s.mesh.V.row(sheet * n + j * kSide + i) << i + 0.37 * sheet, j + 0.29 * sheet, sheet == 0 ? 10 : 12;
      }
    }
    for (int j = 0; j + 1 < kSide; ++j) {
      for (int i = 0; i + 1 < kSide; ++i) {
        const int a = sheet * n + j * kSide + i;
        s.mesh.F.row(f++) << a, a + 1, a + kSide + 1;
        s.mesh.F.row(f++) << a, a + kSide + 1, a + kSide;
      }
    }
  }
  s.spike = kSide / 2 * kSide + kSide / 2;
  s.mesh.V(s.spike, 2) = 15;
  s.paths.status.assign(2 * n, VertexStatus::kMapped);
  s.paths.last_origin = s.mesh.V;
  s.paths.last_origin.col(2).setZero();
  s.paths.last_direction = mesh::Vertices::Zero(2 * n, 3);
  s.paths.last_direction.col(2).setOnes();
  return s;
}

TEST(ResolveFolds, ASpikeThroughAnotherSheetSlidesBackAlongItsRay) {
  TwoSheets s = SpikeThroughASheet();
  FoldReport folds = FindFolds(s.mesh);
  ASSERT_FALSE(folds.folded_faces.empty());
  const FoldResolution r = ResolveFolds(s.paths, {}, {}, {}, s.mesh, folds);
  EXPECT_EQ(r.folded_faces_before, static_cast<int>(FindFolds(SpikeThroughASheet().mesh).folded_faces.size()));
  EXPECT_EQ(r.folded_faces_after, 0);
  EXPECT_TRUE(folds.folded_faces.empty());
  EXPECT_TRUE(FindFolds(s.mesh).folded_faces.empty());
  EXPECT_GE(r.rounds, 1);
  EXPECT_GE(r.moved_vertices, 1);
  EXPECT_LT(s.mesh.V(s.spike, 2), 12);  // back below sheet B
  // Every vertex still on its own ray: only z moved.
  const TwoSheets start = SpikeThroughASheet();
  EXPECT_EQ(s.mesh.V.leftCols(2), start.mesh.V.leftCols(2));
}

TEST(ResolveFolds, FixedVerticesAndARisingCostKeepTheSculptureAsItWas) {
  const TwoSheets start = SpikeThroughASheet();
  {
    TwoSheets s = SpikeThroughASheet();
    FoldReport folds = FindFolds(s.mesh);
    ASSERT_FALSE(folds.folded_faces.empty());
    std::vector<std::uint8_t> fixed(s.mesh.NumVertices(), 1);
    const FoldResolution r = ResolveFolds(s.paths, fixed, {}, {}, s.mesh, folds);
    EXPECT_EQ(r.moved_vertices, 0);
    EXPECT_EQ(r.folded_faces_after, r.folded_faces_before);
    EXPECT_EQ(s.mesh.V, start.mesh.V);
  }
  {
    // A cost that rises when the spike moves: no round may be kept.
    TwoSheets s = SpikeThroughASheet();
    FoldReport folds = FindFolds(s.mesh);
    ASSERT_FALSE(folds.folded_faces.empty());
    const int spike = s.spike;
    const FoldCost cost = [spike](const mesh::TriMesh& m) { return std::abs(m.V(spike, 2) - 15); };
    const FoldResolution r = ResolveFolds(s.paths, {}, {}, cost, s.mesh, folds);
    EXPECT_EQ(r.rounds, 0);
    EXPECT_EQ(r.moved_vertices, 0);
    EXPECT_EQ(s.mesh.V, start.mesh.V);
    EXPECT_EQ(r.cost_after, r.cost_before);
  }
}

TEST(ResolveFolds, BadOptionsNameTheField) {
  TwoSheets s = SpikeThroughASheet();
  FoldReport folds = FindFolds(s.mesh);
  FoldResolutionOptions options;
  options.min_distance_fraction = 0;
  EXPECT_EQ(test_support::MessageOf([&] { ResolveFolds(s.paths, {}, options, {}, s.mesh, folds); }),
            "fold resolution: min_distance_fraction = 0: must be in (0, 1]");
  options = {};
  options.rounds = -1;
  EXPECT_EQ(test_support::MessageOf([&] { ResolveFolds(s.paths, {}, options, {}, s.mesh, folds); }),
            "fold resolution: rounds = -1: must be in 0..100");
}

TEST(ResolveFolds, GlassSpheresFoldLessAndLookNoWorse) {
  // Behind two ball lenses the rays cross: 44 % of the faces fold as placed.
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = 128;
  Installation inst = LoadInstallation(test_support::ExampleInstallation("glass-spheres"));
  ASSERT_TRUE(inst.deformation.resolve_folds);  // the default
  const SculptResult resolved = ComputeSculpt(inst, options);
  inst.deformation.resolve_folds = false;
  const SculptResult as_placed = ComputeSculpt(inst, options);
  ASSERT_TRUE(resolved.fold_resolution);
  EXPECT_FALSE(as_placed.fold_resolution);
  const FoldResolution& r = *resolved.fold_resolution;
  std::printf("folded faces %d -> %d, E %.1f -> %.1f, %d vertices moved\n", r.folded_faces_before, r.folded_faces_after,
              r.cost_before, r.cost_after, r.moved_vertices);
  EXPECT_EQ(r.folded_faces_before, static_cast<int>(as_placed.folds.folded_faces.size()));
  EXPECT_LT(r.folded_faces_after, r.folded_faces_before / 2);  // measured 22 207 -> 6 053
  EXPECT_LE(resolved.artifacts.E, as_placed.artifacts.E);
  EXPECT_DOUBLE_EQ(resolved.artifacts.E, r.cost_after);
  EXPECT_GE(resolved.stats.agreement, as_placed.stats.agreement - 0.002);
  // Each moved vertex is still on the last ray of its path, traced again.
  const VertexPaths paths = TraceVertexPaths(*resolved.scene, resolved.installation.viewer.eye, resolved.target,
                                             resolved.installation.trace);
  int moved = 0;
  double worst = 0;
  for (int v = 0; v < as_placed.deformed.mesh.NumVertices(); ++v) {
    const Eigen::Vector3d after = resolved.deformed.mesh.V.row(v).transpose();
    if (after == as_placed.deformed.mesh.V.row(v).transpose()) continue;
    ++moved;
    const Eigen::Vector3d o = paths.last_origin.row(v).transpose(), d = paths.last_direction.row(v).transpose();
    worst = std::max(worst, (after - o - (after - o).dot(d) * d).norm());
    EXPECT_GT((after - o).dot(d), 0);
  }
  EXPECT_LT(worst, 1e-6);  // mm
  EXPECT_EQ(moved, r.moved_vertices);
}

}  // namespace
}  // namespace anamorph::optics
