#include "anamorph/optics/deform.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/analyse_edges.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/transform.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

using testing::Knot;
using testing::PlaneMirror;

TEST(Deform, PlaneMirrorGivesTheExactMirrorImage) {
  for (bool analytic : {true, false}) {
    const OpticsScene scene({PlaneMirror(analytic)});
    const Eigen::Vector3d eye(50, -800, 100);
    const mesh::TriMesh target = Knot();
    const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
    const DeformResult result = PlaceDeformedVertices(target, paths, DeformOptions{});
    ASSERT_EQ(result.mapped, target.NumVertices());
    const double D = mesh::BoundingBox(target.V).diagonal().norm();
    double worst = 0;
    for (int v = 0; v < target.NumVertices(); ++v) {
      const Eigen::Vector3d p = target.V.row(v);
      const Eigen::Vector3d mirrored(p.x(), -p.y(), p.z());
      worst = std::max(worst, (result.mesh.V.row(v).transpose() - mirrored).norm());
    }
    EXPECT_LT(worst, 1e-6 * D) << (analytic ? "analytic" : "mesh");
    // One reflection mirrors the image: the faces were flipped, so the solid stays outward.
    EXPECT_EQ(result.flipped_faces, target.NumFaces());
    EXPECT_NEAR(mesh::SignedVolume(result.mesh.V, result.mesh.F), mesh::SignedVolume(target.V, target.F),
                1e-6 * mesh::SignedVolume(target.V, target.F));
  }
}

TEST(Deform, DeltaAndMuSetTheDistances) {
  const OpticsScene scene({PlaneMirror(true)});
  const Eigen::Vector3d eye(0, -800, 0);
  const mesh::TriMesh target = Knot();
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  DeformOptions options;
  options.delta = 0.5;
  options.mu = 2.0;
  const DeformResult r = PlaceDeformedVertices(target, paths, options);
  for (int v = 0; v < target.NumVertices(); v += 97) {
    const double s = (r.mesh.V.row(v) - paths.last_origin.row(v)).norm();
    EXPECT_NEAR(s, 0.5 * r.diagonal + 2.0 * (paths.distance[v] - r.d_min), 1e-9 * r.diagonal);
  }
  options.mu = -1;
  try {
    PlaceDeformedVertices(target, paths, options);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "deformation.mu = -1: must be > 0");
  }
}

TEST(Deform, VerticesSeenDirectlyAreKeptOrDroppedAndTheirBorderTears) {
  // A small mirror: part of the target is seen past it.
  ShapeSpec disk;
  disk.type = ShapeType::kDisk;
  disk.radius = 40;
  const OpticsScene scene({testing::ShapeElement("disk", disk, Material::kMirror, 1,
                                                 Eigen::Affine3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())))});
  const Eigen::Vector3d eye(0, -800, 0);
  const mesh::TriMesh target = mesh::Transformed(mesh::MakeIcosphere(3, 60), Eigen::Affine3d(Eigen::Translation3d(0, 200, 0)));
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  DeformOptions keep;
  const DeformResult kept = PlaceDeformedVertices(target, paths, keep);
  EXPECT_GT(kept.mapped, 0);
  EXPECT_GT(kept.unmapped, 0);
  EXPECT_EQ(kept.mapped + kept.unmapped, target.NumVertices());
  EXPECT_GT(kept.torn_faces, 0);
  for (int v = 0; v < target.NumVertices(); ++v) {
    if (paths.status[v] == VertexStatus::kDirect) {
      EXPECT_EQ(kept.mesh.V.row(v), target.V.row(v));
    }
  }
  DeformOptions drop;
  drop.unmapped = UnmappedPolicy::kDrop;
  const DeformResult dropped = PlaceDeformedVertices(target, paths, drop);
  EXPECT_GT(dropped.dropped_faces, 0);
  // Every target face is kept, dropped, torn or (a spike of the tear) removed before capping; caps come on top.
  EXPECT_EQ(dropped.mesh.NumFaces() - dropped.caps.cap_faces + dropped.caps.spikes_removed + dropped.dropped_faces +
                dropped.torn_faces,
            target.NumFaces());
  EXPECT_EQ(dropped.caps.first_cap_face, dropped.mesh.NumFaces() - dropped.caps.cap_faces);
  EXPECT_TRUE(mesh::AnalyseEdges(dropped.mesh.F, dropped.mesh.NumVertices()).Closed());  // the icosphere was closed
  EXPECT_EQ(dropped.mesh.NumVertices(), target.NumVertices());  // indices stay those of the target
}

TEST(Deform, RaysThroughMeshVerticesAndEdgesAndGrazingRaysStayFinite) {
  // Aim exactly at the vertices and edge midpoints of a coarse mesh mirror,
  // and at its rim from the side.
  OpticalElement wall = PlaneMirror(false);
  ShapeSpec coarse;
  coarse.type = ShapeType::kPlane;
  coarse.width = 1000;
  coarse.length = 1000;
  coarse.resolution = 16;  // 2 x 2 cells
  wall.mesh = mesh::Transformed(TessellateShape(coarse), Eigen::Affine3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
  const OpticsScene scene({wall});
  const Eigen::Vector3d eye(0, -600, 0);
  mesh::TriMesh target;
  target.V.resize(wall.mesh.NumVertices() * 2 + 2, 3);
  int n = 0;
  for (int v = 0; v < wall.mesh.NumVertices(); ++v) {
    const Eigen::Vector3d on_mirror = wall.mesh.V.row(v);
    target.V.row(n++) = (eye + 1.5 * (on_mirror - eye)).transpose();  // behind the vertex
    const Eigen::Vector3d mid = 0.5 * (on_mirror + Eigen::Vector3d(wall.mesh.V.row((v + 1) % wall.mesh.NumVertices())));
    target.V.row(n++) = (eye + 1.5 * (mid - eye)).transpose();
  }
  target.V.row(n++) << 0, 1e-9, 0;        // just behind the mirror, straight ahead
  target.V.row(n++) << 499.999, 1e-3, 0;  // grazing the rim
  target.F.resize(0, 3);
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {});
  for (int v = 0; v < n; ++v) {
    EXPECT_NE(paths.status[v], VertexStatus::kFailed) << v;
    if (paths.status[v] == VertexStatus::kMapped) {
      EXPECT_TRUE(paths.last_origin.row(v).allFinite());
      EXPECT_TRUE(paths.last_direction.row(v).allFinite());
      EXPECT_NEAR(paths.last_direction.row(v).norm(), 1.0, 1e-12);
      EXPECT_LT(paths.last_direction(v, 1), 0);  // reflected back toward the viewer's side
    }
  }
  EXPECT_GE(std::count(paths.status.begin(), paths.status.end(), VertexStatus::kMapped), n - 2);
}

TEST(Deform, MaxBouncesIsCountedNeverNaN) {
  // Two parallel mirrors facing each other: a tilted ray bounces between them.
  ShapeSpec plane;
  plane.type = ShapeType::kPlane;
  plane.width = 40000;
  plane.length = 40000;
  const Eigen::Affine3d facing_down = Eigen::Translation3d(0, 0, 100) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  const OpticsScene scene({testing::ShapeElement("floor", plane, Material::kMirror, 1, Eigen::Affine3d::Identity()),
                           testing::ShapeElement("ceiling", plane, Material::kMirror, 1, facing_down)});
  mesh::TriMesh target;
  target.V.resize(1, 3);
  target.V << 300, 0, -10;
  target.F.resize(0, 3);
  const VertexPaths paths = TraceVertexPaths(scene, Eigen::Vector3d(0, 0, 50), target, {.max_bounces = 5});
  EXPECT_EQ(paths.status[0], VertexStatus::kMaxBounces);
  EXPECT_EQ(paths.bounces[0], 5);
  EXPECT_TRUE(paths.last_origin.row(0).allFinite());
}

}  // namespace
}  // namespace anamorph::optics
