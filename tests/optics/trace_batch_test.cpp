// The wavefront tracer (TracePaths) against the one-ray tracer (TracePath),
// the batched scene queries against the one-ray ones, and the renders
// against the thread count: batching is a speed-up only, never a change in
// what is traced.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "anamorph/mesh/primitives.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/trace_path.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

using testing::ShapeElement;

// A glass sphere as a mesh, an analytic mirror sphere beside it and a plane
// mirror mesh behind both: refraction, reflection, TIR, misses, and rays that
// meet all three, with mesh and analytic elements in the same batch.
std::vector<OpticalElement> MixedScene() {
  ShapeSpec sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = 50;
  sphere.resolution = 64;
  ShapeSpec ball = sphere;
  ball.radius = 40;
  ShapeSpec plane;
  plane.type = ShapeType::kPlane;
  plane.width = plane.length = 600;
  plane.resolution = 64;
  return {ShapeElement("glass", sphere, Material::kDielectric, 1.5, Eigen::Affine3d::Identity(), false),
          ShapeElement("ball", ball, Material::kMirror, 1.0, Eigen::Affine3d(Eigen::Translation3d(120, 10, 0))),
          ShapeElement("plane", plane, Material::kMirror, 1.0,
                       Eigen::Translation3d(0, 0, -150) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()), false)};
}

// A fan of rays from one eye over the scene; 41 x 39 = 1599 rays, so the
// last packets of a batch are partial.
std::vector<Ray> Fan(const Eigen::Vector3d& eye) {
  std::vector<Ray> rays;
  for (int i = 0; i < 41; ++i) {
    for (int j = 0; j < 39; ++j) {
      const Eigen::Vector3d target(-200 + 400.0 * i / 40 + 0.0137 * j, -180 + 360.0 * j / 38, -150);
      rays.push_back(Ray{eye, (target - eye).normalized()});
    }
  }
  return rays;
}

void ExpectSamePath(const TracedPath& a, const TracedPath& b, int ray) {
  SCOPED_TRACE("ray " + std::to_string(ray));
  EXPECT_EQ(a.end, b.end);
  EXPECT_EQ(a.bounces, b.bounces);
  EXPECT_EQ(a.reflections, b.reflections);
  EXPECT_EQ(a.tir, b.tir);
  EXPECT_EQ(a.signature, b.signature);
  ASSERT_EQ(a.first_hit.has_value(), b.first_hit.has_value());
  // A face reported at a shared edge may differ; the double-precision point does not.
  if (a.first_hit) {
    EXPECT_LT((*a.first_hit - *b.first_hit).norm(), 1e-6);
  }
  EXPECT_LT((a.last_origin - b.last_origin).norm(), 1e-6);
  EXPECT_LT((a.last_direction - b.last_direction).norm(), 1e-9);
}

TEST(TraceBatch, TheWavefrontTracesWhatTheOneRayTracerTraces) {
  const OpticsScene scene(MixedScene());
  const std::vector<Ray> rays = Fan(Eigen::Vector3d(30, -20, 400));
  std::vector<double> t_max(rays.size(), std::numeric_limits<double>::infinity());
  t_max[7] = 100;  // a first segment that ends before the optics
  std::vector<TracedPath> batch(rays.size());
  TracePaths(scene, nullptr, rays, t_max, {}, batch);
  int refracted = 0, reflected_twice = 0, reflected_once = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    ExpectSamePath(batch[i], TracePath(scene, nullptr, rays[i], t_max[i], {}), static_cast<int>(i));
    refracted += batch[i].bounces > batch[i].reflections;
    reflected_twice += batch[i].reflections >= 2;
    reflected_once += batch[i].bounces == 1 && batch[i].reflections == 1;
  }
  // The fan covers every kind of path, or the comparison proves little.
  EXPECT_GT(refracted, 50);
  EXPECT_GT(reflected_twice, 5);
  EXPECT_GT(reflected_once, 50);
  EXPECT_EQ(batch[7].bounces, 0);
}

TEST(TraceBatch, TheOccluderIsMetInTheSameBatchAsTheOptics) {
  const OpticsScene scene(MixedScene());
  const mesh::TriMesh blocker = mesh::MakeBox(Eigen::Vector3d(-300, -300, 250), Eigen::Vector3d(300, 300, 260));
  const MeshScene occluder(blocker);
  const std::vector<Ray> rays = Fan(Eigen::Vector3d(-10, 15, 200));
  const std::vector<double> t_max(rays.size(), std::numeric_limits<double>::infinity());
  std::vector<TracedPath> batch(rays.size());
  TracePaths(scene, &occluder, rays, t_max, {}, batch);
  int occluded = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const TracedPath one = TracePath(scene, &occluder, rays[i], t_max[i], {});
    ExpectSamePath(batch[i], one, static_cast<int>(i));
    if (one.end == PathEnd::kOccluder) {
      ++occluded;
      EXPECT_EQ(batch[i].occluder_hit.face, one.occluder_hit.face);
    }
  }
  EXPECT_GT(occluded, 500);  // the reflections off the plane come back up to the box
}

TEST(TraceBatch, BatchedSceneQueriesAnswerAsOneRayQueries) {
  const OpticsScene scene(MixedScene());
  const std::vector<Ray> rays = Fan(Eigen::Vector3d(5, 7, 300));
  std::vector<QueryOptions> options(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    options[i].t_min = (i % 3) * 10.0;  // per-ray options stay per ray
    options[i].t_max = i % 5 == 0 ? 320.0 : std::numeric_limits<double>::infinity();
  }
  std::vector<std::optional<SurfaceHit>> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size());
  scene.Intersect(rays, options, hits);
  scene.Occluded(rays, options, occluded);
  int met = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const std::optional<SurfaceHit> one = scene.Intersect(rays[i], options[i]);
    ASSERT_EQ(hits[i].has_value(), one.has_value()) << i;
    EXPECT_EQ(occluded[i] != 0, scene.Occluded(rays[i], options[i])) << i;
    EXPECT_EQ(occluded[i] != 0, one.has_value()) << i;
    if (!one) continue;
    ++met;
    EXPECT_EQ(hits[i]->element, one->element);
    EXPECT_NEAR(hits[i]->t, one->t, 1e-6);
  }
  EXPECT_GT(met, 400);
}

TEST(TraceBatch, MeshSceneBatchesAnswerAsOneRayQueries) {
  const mesh::TriMesh knot = mesh::MakeTorusKnot({});
  const MeshScene scene(knot);
  std::vector<RaySegment> segments;
  for (int i = 0; i < 997; ++i) {
    const double a = 0.013 * i, b = 0.0071 * i;
    const Eigen::Vector3d d(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), std::sin(b));
    segments.push_back(RaySegment{Ray{Eigen::Vector3d(0.3, -0.2, 0.1), d}, 0.0, i % 4 == 0 ? 50.0 : 1e9});
  }
  std::vector<std::optional<MeshHit>> hits(segments.size());
  scene.Intersect(segments, hits);
  int met = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const auto one = scene.Intersect(segments[i].ray, segments[i].t_min, segments[i].t_max);
    ASSERT_EQ(hits[i].has_value(), one.has_value()) << i;
    if (!one) continue;
    ++met;
    EXPECT_EQ(hits[i]->face, one->face) << i;
    EXPECT_NEAR(hits[i]->t, one->t, 1e-4) << i;
  }
  EXPECT_GT(met, 100);
}

TEST(TraceBatch, RendersDoNotDependOnTheThreadCount) {
  const OpticsScene scene(MixedScene());
  mesh::TorusKnotOptions k;
  k.radius = 60;
  k.tube_radius = 15;
  const mesh::TriMesh knot = mesh::Transformed(mesh::MakeTorusKnot(k), Eigen::Affine3d(Eigen::Translation3d(0, 0, 150)));
  const MeshScene target(knot);
  CameraSpec spec;
  spec.eye = Eigen::Vector3d(20, -30, 500);
  spec.look_at = Eigen::Vector3d(0, 0, 0);
  spec.up = Eigen::Vector3d::UnitY();
  spec.fov_deg = 50;
  spec.width = 123;  // not a multiple of the tile size
  spec.height = 77;
  const Camera camera(spec);
  auto render = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return std::make_pair(RenderIntended(target, camera), RenderPhysical(scene, target, camera, {}));
  };
  const auto one = render(1), two = render(2);
  for (const auto* pair : {&one, &two}) {
    EXPECT_GT(std::count_if(pair->second.face.begin(), pair->second.face.end(), [](int f) { return f >= 0; }), 100);
  }
  EXPECT_EQ(one.first.face, two.first.face);
  EXPECT_EQ(one.first.u, two.first.u);
  EXPECT_EQ(one.second.face, two.second.face);
  EXPECT_EQ(one.second.u, two.second.u);
  EXPECT_EQ(one.second.v, two.second.v);
  EXPECT_EQ(one.second.signature, two.second.signature);
  EXPECT_EQ(one.second.via_optics, two.second.via_optics);
}

}  // namespace
}  // namespace anamorph::optics
