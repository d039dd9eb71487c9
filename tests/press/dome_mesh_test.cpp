#include "anamorph/press/dome_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/validate.h"
#include "anamorph/press/bulge_model.h"

namespace anamorph::press {
namespace {

TEST(DomeMesh, SphericalCapOverTheDie) {
  const double a = 500.0, h = 120.0;
  const mesh::TriMesh m = MakeDomeMesh(a, h, {64, 256});
  const double R = DomeRadius(a, h);
  double z_max = -1e9, rim_max = 0.0;
  for (int i = 0; i < m.NumVertices(); ++i) {
    const Eigen::Vector3d v = m.V.row(i);
    // On the sphere of radius R centred at (0, 0, h - R).
    EXPECT_NEAR((v - Eigen::Vector3d(0, 0, h - R)).norm(), R, 1e-6);
    z_max = std::max(z_max, v.z());
    EXPECT_GE(v.z(), -1e-9);
    rim_max = std::max(rim_max, std::hypot(v.x(), v.y()));
  }
  EXPECT_DOUBLE_EQ(z_max, h);
  EXPECT_NEAR(rim_max, a, 1e-6);
  // Outward (+Z side) winding: every face normal points up.
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    EXPECT_GT((p1 - p0).cross(p2 - p0).z(), 0.0) << f;
  }
  // Surface area of the cap: 2 pi R h.
  double area = 0.0;
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    area += 0.5 * (p1 - p0).cross(p2 - p0).norm();
  }
  EXPECT_NEAR(area, 2.0 * std::numbers::pi * R * h, 0.002 * 2.0 * std::numbers::pi * R * h);
  EXPECT_THROW(MakeDomeMesh(a, 0.0), Error);
  EXPECT_THROW(MakeDomeMesh(a, h, {0, 10}), Error);
}

}  // namespace
}  // namespace anamorph::press
