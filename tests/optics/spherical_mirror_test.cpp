// Reflection points on a spherical mirror against Alhazen's problem, solved
// here independently: in the plane through the centre, the eye and the
// deformed point, find the points of the circle where the normal bisects the
// directions to the eye and to the point.
#include <gtest/gtest.h>

#include <cmath>

#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/optics/deform.h"
#include "test_scenes.h"

namespace anamorph::optics {
namespace {

std::vector<Eigen::Vector3d> AlhazenPoints(const Eigen::Vector3d& C, double R, const Eigen::Vector3d& E,
                                           const Eigen::Vector3d& P, bool concave) {
  const Eigen::Vector3d u = (E - C).normalized();
  Eigen::Vector3d v = (P - C) - (P - C).dot(u) * u;
  v = v.norm() > 1e-12 ? v.normalized() : u.unitOrthogonal();
  auto point = [&](double phi) { return C + R * (std::cos(phi) * u + std::sin(phi) * v); };
  // g(phi) = tangential component of the bisector of the two unit directions.
  auto g = [&](double phi) {
    const Eigen::Vector3d Q = point(phi);
    const Eigen::Vector3d tangent = -std::sin(phi) * u + std::cos(phi) * v;
    return tangent.dot((E - Q).normalized() + (P - Q).normalized());
  };
  std::vector<Eigen::Vector3d> roots;
  const int samples = 20000;
  for (int i = 0; i < samples; ++i) {
    double a = 2 * M_PI * i / samples, b = 2 * M_PI * (i + 1) / samples;
    double ga = g(a), gb = g(b);
    if (ga * gb > 0) continue;
    for (int it = 0; it < 100; ++it) {
      const double m = 0.5 * (a + b), gm = g(m);
      if (ga * gm <= 0) {
        b = m;
        gb = gm;
      } else {
        a = m;
        ga = gm;
      }
    }
    const Eigen::Vector3d Q = point(0.5 * (a + b));
    const Eigen::Vector3d n = (Q - C).normalized();
    // Physically valid: both the eye and the point on the reflecting side.
    const double side_e = n.dot(E - Q), side_p = n.dot(P - Q);
    if (concave ? (side_e < 0 && side_p < 0) : (side_e > 0 && side_p > 0)) roots.push_back(Q);
  }
  return roots;
}

void CheckAgainstAlhazen(bool concave, bool analytic) {
  const double R = 200;
  const Eigen::Vector3d C(0, 0, 0);
  ShapeSpec shape;
  shape.type = concave ? ShapeType::kSphericalCap : ShapeType::kSphere;
  shape.radius = R;
  shape.aperture = 2 * R * std::sin(60 * M_PI / 180);
  shape.resolution = 512;
  // The cap's sphere centre is at (0, 0, -R) in its frame: move it to C, opening toward -y.
  const Eigen::Affine3d placement =
      concave ? Eigen::Affine3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(0, 0, R))
              : Eigen::Affine3d::Identity();
  const OpticsScene scene({testing::ShapeElement("mirror", shape, Material::kMirror, 1, placement, analytic)});
  const Eigen::Vector3d eye = concave ? Eigen::Vector3d(30, -120, 20) : Eigen::Vector3d(0, -900, 150);
  mesh::TriMesh target = mesh::MakeIcosphere(2, concave ? 20 : 40);
  target = mesh::Transformed(target, Eigen::Affine3d(Eigen::Translation3d(concave ? 10 : 60, concave ? 260 : 20,
                                                                                concave ? -15 : -40)));
  const VertexPaths paths = TraceVertexPaths(scene, eye, target, {.max_bounces = 1, .smoothing = true});
  DeformOptions options;
  options.delta = 0.7;
  const DeformResult deformed = PlaceDeformedVertices(target, paths, options);
  int checked = 0;
  double worst = 0;
  for (int v = 0; v < target.NumVertices(); ++v) {
    if (paths.status[v] != VertexStatus::kMapped || paths.bounces[v] != 1) continue;
    const Eigen::Vector3d q = paths.last_origin.row(v);  // the reflection point (offset by a few ulps)
    const Eigen::Vector3d p = deformed.mesh.V.row(v);
    const auto roots = AlhazenPoints(C, R, eye, p, concave);
    ASSERT_FALSE(roots.empty()) << "vertex " << v;
    double nearest = 1e300;
    for (const auto& r : roots) nearest = std::min(nearest, (r - q).norm());
    worst = std::max(worst, nearest);
    ++checked;
  }
  EXPECT_GT(checked, target.NumVertices() / 2);
  EXPECT_LT(worst, 1e-4 * R) << (concave ? "concave" : "convex") << (analytic ? " analytic" : " mesh");
}

TEST(SphericalMirror, ConvexReflectionPointsSolveAlhazen) { CheckAgainstAlhazen(false, true); }
TEST(SphericalMirror, ConcaveReflectionPointsSolveAlhazen) { CheckAgainstAlhazen(true, true); }
TEST(SphericalMirror, FineMeshWithSmoothingSolvesAlhazenToo) {
  CheckAgainstAlhazen(false, false);
  CheckAgainstAlhazen(true, false);
}

}  // namespace
}  // namespace anamorph::optics
