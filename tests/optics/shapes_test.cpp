#include "anamorph/optics/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"

namespace anamorph::optics {
namespace {

double F(const QuadricPatch& q, const Eigen::Vector3d& p) { return p.dot(q.A * p) + 2 * q.b.dot(p) + q.c; }

bool InClip(const LocalClip& c, const Eigen::Vector3d& p) {
  const double tol = 1e-9;
  return p.z() >= c.z_min - tol && p.z() <= c.z_max + tol && std::abs(p.x()) <= c.half_x + tol &&
         std::abs(p.y()) <= c.half_y + tol && p.head<2>().norm() <= c.radial_max + tol;
}

ShapeSpec Spec(ShapeType type) {
  return {.type = type, .radius = 120, .width = 200, .length = 150, .height = 90, .aperture = 180, .focal_length = 75,
          .resolution = 64};
}

TEST(Shapes, TessellationLiesOnTheAnalyticSurfaceWithItsNormals) {
  for (ShapeType type : {ShapeType::kPlane, ShapeType::kDisk, ShapeType::kSphere, ShapeType::kSphericalCap,
                         ShapeType::kParaboloid, ShapeType::kCylinder, ShapeType::kCone}) {
    const ShapeSpec s = Spec(type);
    const std::vector<QuadricPatch> patches = ShapePatches(s);
    const mesh::TriMesh m = TessellateShape(s);
    ASSERT_GT(m.NumFaces(), 0) << ToString(type);
    for (int v = 0; v < m.NumVertices(); ++v) {
      const Eigen::Vector3d p = m.V.row(v);
      // The vertex is on some patch, inside its clip, and its normal is that patch's.
      bool on_patch = false;
      for (const auto& q : patches) {
        const double gradient = 2 * (q.A * p + q.b).norm();
        if (std::abs(F(q, p)) <= 1e-9 * std::max(1.0, gradient * s.radius) && InClip(q.clip, p)) {
          if ((q.Normal(p) - m.N.row(v).transpose()).norm() < 1e-9) on_patch = true;
        }
      }
      const bool cone_apex = type == ShapeType::kCone && p.head<2>().norm() < 1e-12;  // normal undefined there
      EXPECT_TRUE(on_patch || cone_apex) << ToString(type) << " vertex " << v;
    }
  }
}

TEST(Shapes, ClosedShapesEncloseTheirVolume) {
  const ShapeSpec sphere = Spec(ShapeType::kSphere);
  const ShapeSpec cylinder = Spec(ShapeType::kCylinder);
  ShapeSpec cone = Spec(ShapeType::kCone);
  cone.resolution = 256;
  auto volume = [](const ShapeSpec& s) {
    const mesh::TriMesh m = TessellateShape(s);
    return mesh::SignedVolume(m.V, m.F);
  };
  EXPECT_NEAR(volume(sphere), 4.0 / 3 * M_PI * std::pow(120, 3), 0.005 * 4.0 / 3 * M_PI * std::pow(120, 3));
  EXPECT_NEAR(volume(cylinder), M_PI * 120 * 120 * 90, 0.005 * M_PI * 120 * 120 * 90);
  EXPECT_NEAR(volume(cone), M_PI * 120 * 120 * 90 / 3, 0.01 * M_PI * 120 * 120 * 90 / 3);
}

TEST(Shapes, AnalyticIntersectionOfASphereIsExact) {
  QuadricPatch sphere = ShapePatches(Spec(ShapeType::kSphere))[0];
  sphere.SetWorldFromLocal(Eigen::Translation3d(10, 20, 30) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d origin(10, 20, -500), direction = Eigen::Vector3d(0.05, 0, 1).normalized();
  const auto t = sphere.Intersect(origin, direction, 0, 1e9);
  ASSERT_TRUE(t);
  const Eigen::Vector3d p = origin + *t * direction;
  EXPECT_NEAR((p - Eigen::Vector3d(10, 20, 30)).norm(), 120, 1e-10);
  EXPECT_NEAR(sphere.Normal(p).dot((p - Eigen::Vector3d(10, 20, 30)).normalized()), 1.0, 1e-12);
}

TEST(Shapes, BadParametersNameTheField) {
  ShapeSpec cap = Spec(ShapeType::kSphericalCap);
  cap.aperture = 500;
  try {
    cap.Check("optics[0].shape");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("optics[0].shape.aperture = 500"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseShapeType("cube", "optics[0].shape"), Error);
}

}  // namespace
}  // namespace anamorph::optics
