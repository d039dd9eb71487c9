#include "anamorph/optics/cap_torn_borders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "anamorph/mesh/analyse_edges.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

// A closed knot tube seen past a cone of eye rays (a lens's shadow, here
// only as path signatures): the faces across the cone are torn off as the
// deformation tears them. The caps must close the surface and lie on the
// cone, so that the eye sees them edge-on. Cones of many sizes and
// directions (a fixed sequence, not tuned to one scene), the knot in many
// turns.
TEST(CapTornBorders, ClosesATubeCutByAConeAndContainsTheEyeRays) {
  mesh::TorusKnotOptions knot;
  knot.segments = 400;
  knot.sides = 24;
  knot.radius = 80;
  knot.tube_radius = 22;
  const mesh::TriMesh shape = mesh::MakeTorusKnot(knot);
  std::uint32_t state = 12345;
  auto uniform = [&](double lo, double hi) {  // a portable LCG: the same cases on every machine
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * (state >> 8) / double(1u << 24);
  };
  int cases = 0;
  for (int trial = 0; trial < 12; ++trial) {
    mesh::TriMesh target = shape;
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(uniform(0, M_PI), Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    target.V = target.V * turn.transpose();
    target.V.col(1).array() += uniform(600, 1500);  // in front of the eye, looking along +y
    const Eigen::Vector3d eye = Eigen::Vector3d::Zero();
    const Eigen::Vector3d centre(uniform(-25, 25), 200, uniform(-25, 25));
    const Eigen::Vector3d axis = (centre - eye).normalized();
    const double cone = std::atan(uniform(5, 30) / 200.0);
    VertexPaths paths;
    const int n = target.NumVertices();
    paths.signature.assign(n, 0);
    paths.entry.assign(n, -1);
    int inside = 0;
    for (int v = 0; v < n; ++v) {
      const Eigen::Vector3d to = (target.V.row(v).transpose() - eye).normalized();
      if (std::acos(std::min(1.0, to.dot(axis))) < cone) paths.signature[v] = 7, paths.entry[v] = 0, ++inside;
    }
    if (inside < 100 || inside > n - 100) continue;  // the cone misses the knot, or swallows it
    ++cases;
    mesh::TriMesh torn;
    torn.V = target.V;
    torn.F.resize(target.NumFaces(), 3);
    int kept = 0;
    for (int f = 0; f < target.NumFaces(); ++f) {
      const auto s = [&](int k) { return paths.signature[target.F(f, k)]; };
      if (s(0) == s(1) && s(1) == s(2)) torn.F.row(kept++) = target.F.row(f);
    }
    torn.F.conservativeResize(kept, 3);
    const mesh::EdgeTopology before = mesh::AnalyseEdges(torn.F, n);
    ASSERT_GT(before.border_loops, 1) << "trial " << trial;

    const CapSummary caps = CapTornBorders(target, paths, eye, {centre}, torn);
    const mesh::EdgeTopology after = mesh::AnalyseEdges(torn.F, n);
    EXPECT_TRUE(after.Closed()) << "trial " << trial << ": " << after.border_edges << " open edges, "
                                << after.non_manifold_edges << " non-manifold";
    EXPECT_EQ(after.misoriented_edges, 0) << "trial " << trial;
    EXPECT_EQ(caps.uncapped_loops, 0) << "trial " << trial;
    EXPECT_EQ(caps.capped_loops, caps.loops) << "trial " << trial;
    // (Removing the tear's spikes first may merge or drop a loop: caps.loops counts those left.)
    EXPECT_GE(caps.loops, 1) << "trial " << trial;
    ASSERT_GT(caps.cap_faces, 0) << "trial " << trial;
    EXPECT_EQ(caps.first_cap_face + caps.cap_faces, torn.NumFaces());

    // Edge-on: each cap face's normal is nearly perpendicular to the eye's ray
    // to it (a fan across a loop, face-on to the eye, would read about 1).
    double area = 0, weighted = 0;
    for (int f = caps.first_cap_face; f < torn.NumFaces(); ++f) {
      const Eigen::Vector3d a = torn.V.row(torn.F(f, 0)), b = torn.V.row(torn.F(f, 1)), c = torn.V.row(torn.F(f, 2));
      const Eigen::Vector3d normal = (b - a).cross(c - a);
      if (!(normal.norm() > 0)) continue;
      area += normal.norm();
      weighted += std::abs(normal.normalized().dot(((a + b + c) / 3 - eye).normalized())) * normal.norm();
    }
    std::printf("trial %d: %d loops, %d cap faces, %d spikes removed, area-weighted |cos| to the eye ray %.4f\n", trial,
                caps.loops, caps.cap_faces, caps.spikes_removed, weighted / area);
    EXPECT_LT(weighted / area, 0.1) << "trial " << trial;
  }
  EXPECT_GE(cases, 6);  // most cones cut the knot
}

// Faces seen through a ball lens and faces seen past it tear apart; the caps
// close glass-spheres' knot again. They lie in the tear, on the cone of eye
// rays through each ball's rim: the eye sees them edge-on, in the sliver one
// torn face wide that the faces left. They must hide almost nothing the open
// sculpture showed right (a cap across a loop, face-on to the eye, would hide
// much of a tube's end) and must not lower the agreement.
TEST(CapTornBorders, GlassSpheresSculptureIsClosedAndItsCapsAreSeenEdgeOn) {
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = 256;
  const SculptResult capped = ComputeSculpt(LoadInstallation(test_support::ExampleInstallation("glass-spheres")), options);
  const DeformResult& d = capped.deformed;
  ASSERT_GT(d.torn_faces, 0);
  EXPECT_TRUE(capped.target_closed);
  EXPECT_TRUE(capped.edges.Closed()) << capped.edges.border_edges << " open edges";
  EXPECT_EQ(d.caps.uncapped_loops, 0);
  ASSERT_GT(d.caps.cap_faces, 0);

  Installation open = LoadInstallation(test_support::ExampleInstallation("glass-spheres"));
  open.deformation.cap_torn = false;
  const SculptResult torn = ComputeSculpt(open, options);
  EXPECT_GT(torn.edges.border_edges, 0);
  EXPECT_EQ(torn.deformed.caps.cap_faces, 0);
  int cap_pixels = 0, hiding_right = 0, sculpture_pixels = 0;
  for (size_t i = 0; i < capped.physical.face.size(); ++i) {
    sculpture_pixels += capped.physical.face[i] >= 0;
    if (capped.physical.face[i] < d.caps.first_cap_face) continue;
    ++cap_pixels;
    hiding_right += torn.stats.error_px[i] <= 1.0f;  // NaN (nothing or nothing intended) is not right
  }
  std::printf("%d cap faces; %d of %d sculpture pixels show a cap, %d of them were right without it; agreement %.4f "
              "capped, %.4f open\n", d.caps.cap_faces, cap_pixels, sculpture_pixels, hiding_right,
              capped.stats.agreement, torn.stats.agreement);
  EXPECT_LT(hiding_right, sculpture_pixels / 100);
  EXPECT_LT(cap_pixels, sculpture_pixels / 20);
  EXPECT_GE(capped.stats.agreement, torn.stats.agreement - 0.002);
}

}  // namespace
}  // namespace anamorph::optics
