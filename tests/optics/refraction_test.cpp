// Refraction through slabs, spheres and nested media against closed-form optics.
#include <gtest/gtest.h>

#include <cmath>

#include "anamorph/optics/trace_path.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

constexpr double kDeg = M_PI / 180;

TEST(Refraction, ThickSlabShiftsTheRayByTheLateralOffset) {
  const double thickness = 40, n = 1.5;
  const OpticsScene scene({testing::BoxElement("slab", {-500, -500, 0}, {500, 500, thickness}, n)});
  for (double angle : {0.0, 20.0, 45.0, 70.0}) {
    const Eigen::Vector3d d(std::sin(angle * kDeg), 0, -std::cos(angle * kDeg));
    const Ray ray{Eigen::Vector3d(-100, 3, 200), d};
    const TracedPath path = TracePath(scene, nullptr, ray, 1e9, {});
    ASSERT_EQ(path.end, PathEnd::kEscaped);
    ASSERT_EQ(path.bounces, 2);
    EXPECT_NEAR((path.last_direction - d).norm(), 0, 1e-9) << angle;  // leaves parallel
    // Distance between the incoming and outgoing lines: t sin(a - b) / cos(b).
    const double inside = std::asin(std::sin(angle * kDeg) / n);
    const double expected = thickness * std::sin(angle * kDeg - inside) / std::cos(inside);
    const Eigen::Vector3d w = path.last_origin - ray.origin;
    EXPECT_NEAR((w - w.dot(d) * d).norm(), expected, 1e-6) << angle;
  }
}

TEST(Refraction, GlassSphereMatchesTheTwoRefractionFormula) {
  const double R = 100, n = 1.5;
  ShapeSpec sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = R;
  for (bool analytic : {true, false}) {
    sphere.resolution = analytic ? 64 : 512;
    const OpticsScene scene({testing::ShapeElement("ball", sphere, Material::kDielectric, n, Eigen::Affine3d::Identity(), analytic)});
    for (double b : {0.0, 20.0, 55.0, 90.0, 99.0}) {
      const Eigen::Vector3d d(0, 1, 0);
      const Ray ray{Eigen::Vector3d(b, -1000, 0), d};
      const TracedPath path = TracePath(scene, nullptr, ray, 1e9, {});
      ASSERT_EQ(path.bounces, 2) << b;
      // Deviation of a ray through a sphere: 2 (theta_i - theta_t), toward the axis.
      const double ti = std::asin(b / R), tt = std::asin(b / (n * R));
      const double deviation = std::acos(std::clamp(path.last_direction.dot(d), -1.0, 1.0));
      const double tolerance = analytic ? 1e-9 : 2e-4;
      EXPECT_NEAR(deviation, 2 * (ti - tt), tolerance) << b << (analytic ? " analytic" : " mesh");
      if (b > 0) {
        EXPECT_LT(path.last_direction.x(), 0);  // bent toward the axis
      }
      // By symmetry the outgoing line passes the centre at the same distance b.
      const Eigen::Vector3d o = path.last_origin;
      const Eigen::Vector3d u = path.last_direction;
      EXPECT_NEAR((o - o.dot(u) * u).norm(), b, analytic ? 1e-7 : 0.05) << b;
    }
  }
}

TEST(Refraction, TotalInternalReflectionIsDetectedAndRecorded) {
  // Enter a glass block through its top: every such ray meets a side face
  // beyond the critical angle (90 - 41.8 > 41.8 degrees) and reflects.
  const OpticsScene scene({testing::BoxElement("block", {0, -50, 0}, {100, 50, 100}, 1.5)});
  const Eigen::Vector3d d = Eigen::Vector3d(std::sin(60 * kDeg), 0, -std::cos(60 * kDeg));
  const TracedPath path = TracePath(scene, nullptr, Ray{Eigen::Vector3d(60, 0, 100) - 30 * d, d}, 1e9, {});
  EXPECT_TRUE(path.tir);
  EXPECT_EQ(path.events[0].kind, EventKind::kRefract);
  EXPECT_EQ(path.events[1].kind, EventKind::kTotalInternalReflection);
  EXPECT_EQ(path.reflections, 1);
  EXPECT_EQ(path.end, PathEnd::kEscaped);
}

TEST(Refraction, GlassOnWaterUsesTheGlassWaterPairAtTheirInterface) {
  // A glass block resting on a water block (shared face z = 0). Inside the
  // glass the ray meets the interface at 50 degrees: beyond glass/air's
  // critical angle (41.8) but below glass/water's (62.5), so it must enter
  // the water at asin(1.5 sin 50 / 1.33) = 59.77 degrees.
  const OpticsScene scene({testing::BoxElement("glass", {-100, -100, 0}, {100, 100, 50}, 1.5),
                           testing::BoxElement("water", {-100, -100, -200}, {100, 100, 0}, 1.33)});
  const double inside_glass = 40 * kDeg;  // to the side face's normal (-x)
  const double outside = std::asin(1.5 * std::sin(inside_glass));
  const Eigen::Vector3d d(std::cos(outside), 0, -std::sin(outside));
  const Eigen::Vector3d entry(-100, 0, 30);
  const TracedPath path = TracePath(scene, nullptr, Ray{entry - 10 * d, d}, 1e9, {});
  ASSERT_GE(path.bounces, 2);
  EXPECT_EQ(path.events[0].kind, EventKind::kRefract);
  EXPECT_EQ(path.events[1].kind, EventKind::kRefract);  // into the water, not reflected
  // Direction in the water after the interface (the second event).
  const Ray probe{entry - 10 * d, d};
  TraceOptions two;
  two.max_bounces = 2;
  const TracedPath at_water = TracePath(scene, nullptr, probe, 1e9, two);
  const double angle_in_water = std::acos(-at_water.last_direction.z());
  EXPECT_NEAR(angle_in_water, std::asin(1.5 * std::sin(50 * kDeg) / 1.33), 1e-6);
}

TEST(Refraction, WaterFilledJarRefractsFourTimesAsConcentricShellsPredict) {
  // A glass jar (outer radius 60, wall 5) holding water that fills it. The
  // glass is a closed shell: outer cylinder outward, inner cylinder inward.
  ShapeSpec outer;
  outer.type = ShapeType::kCylinder;
  outer.radius = 60;
  outer.height = 200;
  outer.resolution = 512;
  ShapeSpec inner = outer;
  inner.radius = 55;
  inner.height = 190;  // a 5 mm glass bottom and a 5 mm gap under the lid
  const Eigen::Affine3d raised(Eigen::Translation3d(0, 0, 5));
  mesh::TriMesh inner_mesh = mesh::Transformed(TessellateShape(inner), raised);
  inner_mesh.F.col(1).swap(inner_mesh.F.col(2));
  mesh::TriMesh glass = TessellateShape(outer);
  const int nv = glass.NumVertices(), nf = glass.NumFaces();
  glass.V.conservativeResize(nv + inner_mesh.NumVertices(), 3);
  glass.N.conservativeResize(nv + inner_mesh.NumVertices(), 3);
  glass.F.conservativeResize(nf + inner_mesh.NumFaces(), 3);
  glass.V.bottomRows(inner_mesh.NumVertices()) = inner_mesh.V;
  glass.N.bottomRows(inner_mesh.NumVertices()) = -inner_mesh.N;
  glass.F.bottomRows(inner_mesh.NumFaces()) = inner_mesh.F.array() + nv;
  OpticalElement jar;
  jar.name = "jar";
  jar.material = Material::kDielectric;
  jar.ior = 1.5;
  jar.closed = true;
  jar.mesh = glass;
  OpticalElement water = testing::ShapeElement("water", inner, Material::kDielectric, 1.33, raised, false);
  const OpticsScene scene({jar, water});
  for (double b : {0.0, 15.0, 35.0, 50.0}) {
    const Eigen::Vector3d d(0, 1, 0);
    const TracedPath path = TracePath(scene, nullptr, Ray{Eigen::Vector3d(b, -500, 100), d}, 1e9, {});
    ASSERT_EQ(path.bounces, 4) << b;  // air>glass, glass>water, water>glass, glass>air
    EXPECT_FALSE(path.tir);
    // Concentric interfaces conserve n r sin(theta) = b. Each inward crossing
    // turns the ray toward the axis by (incidence - refraction), each outward
    // one by (refraction - incidence): the four add to twice the inward pair.
    const double a1 = std::asin(b / 60), a1t = std::asin(b / (1.5 * 60));
    const double a2 = std::asin(b / (1.5 * 55)), a2t = std::asin(b / (1.33 * 55));
    const double expected = 2 * ((a1 - a1t) + (a2 - a2t));
    const double turned = std::atan2(-path.last_direction.x(), path.last_direction.y());
    EXPECT_NEAR(turned, expected, 2e-4) << b;
  }
}

}  // namespace
}  // namespace anamorph::optics
