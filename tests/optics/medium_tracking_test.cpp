// Medium tracking through nested dielectric meshes: a "jar of water" made of
// concentric spheres (outer glass, inner glass, water), swept by thousands of
// rays, including rays aimed exactly at vertices and shared edges and water
// that touches or nearly touches the glass. Every path must bend as Snell's
// law at each sphere predicts in closed form, or end as kFailed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "anamorph/mesh/primitives.h"
#include "anamorph/optics/trace_path.h"

namespace anamorph::optics {
namespace {

constexpr double kOuter = 60, kInner = 55;  // glass wall 5 mm
constexpr double kGlass = 1.5, kWater = 1.33;

// A unit icosphere scaled: its vertices come from sqrt and division only
// (correctly rounded), so the meshes are the same bits on every machine, and
// every sphere has its vertices in the same directions.
mesh::TriMesh Sphere(double radius, bool inward) {
  mesh::TriMesh m = mesh::MakeIcosphere(5, 1.0);
  m.N = m.V;
  m.V *= radius;
  if (inward) {
    m.F.col(1).swap(m.F.col(2));
    m.N = -m.N;
  }
  return m;
}

OpticalElement Element(const std::string& name, double ior, mesh::TriMesh m) {
  OpticalElement e;
  e.name = name;
  e.material = Material::kDielectric;
  e.ior = ior;
  e.closed = true;
  e.mesh = std::move(m);
  return e;
}

// The glass: a closed shell, the outer sphere outward and the inner inward.
OpticalElement GlassShell() {
  const mesh::TriMesh outer = Sphere(kOuter, false), inner = Sphere(kInner, true);
  mesh::TriMesh shell;
  const int nv = outer.NumVertices(), nf = outer.NumFaces();
  shell.V.resize(2 * nv, 3);
  shell.N.resize(2 * nv, 3);
  shell.F.resize(2 * nf, 3);
  shell.V << outer.V, inner.V;
  shell.N << outer.N, inner.N;
  shell.F << outer.F, (inner.F.array() + nv).matrix();
  return Element("glass", kGlass, shell);
}

struct Layer {
  double radius, n_outside, n_inside;
};

// Concentric spheres conserve n r sin(theta) = b. Each inward crossing turns
// the ray toward the centre by (incidence - refraction); the way out mirrors
// the way in. Returns the total deviation, or nullopt for paths with total
// internal reflection (kept out of the sweep).
std::optional<double> ConcentricDeviation(const std::vector<Layer>& layers, double b) {
  double deviation = 0;
  for (const Layer& l : layers) {
    if (b >= l.n_outside * l.radius) break;  // passes outside this sphere
    const double s_in = b / (l.n_outside * l.radius), s_out = b / (l.n_inside * l.radius);
    if (s_out >= 1) return std::nullopt;
    deviation += 2 * (std::asin(s_in) - std::asin(s_out));
  }
  return deviation;
}

struct SweepResult {
  int rays = 0, failed = 0, wrong = 0;
  std::string first_wrong;
};

// Water of radius kInner - gap; the glass elements listed before or after it
// (Embree may then report either of two coincident surfaces first).
SweepResult Sweep(double gap, bool water_first, const std::vector<Ray>& rays, double tolerance) {
  const OpticalElement glass = GlassShell();
  const OpticalElement water = Element("water", kWater, Sphere(kInner - gap, false));
  std::vector<OpticalElement> elements = water_first ? std::vector<OpticalElement>{water, glass}
                                                     : std::vector<OpticalElement>{glass, water};
  const OpticsScene scene(std::move(elements));
  std::vector<Layer> layers = {{kOuter, 1.0, kGlass}};
  // A gap the tracer cannot resolve is one glass/water interface; a wider
  // one is a thin air layer with two interfaces of its own.
  const bool resolved = gap > 4 * scene.resolution();
  if (resolved) {
    layers.push_back({kInner, kGlass, 1.0});
    layers.push_back({kInner - gap, 1.0, kWater});
  } else {
    layers.push_back({kInner, kGlass, kWater});
  }
  const int interfaces = static_cast<int>(layers.size());
  SweepResult result;
  for (const Ray& ray : rays) {
    const Eigen::Vector3d to_centre = -ray.origin;
    const Eigen::Vector3d across = to_centre - to_centre.dot(ray.direction) * ray.direction;
    const double b = across.norm();
    if (b >= 0.9 * kOuter) continue;  // beyond, rays graze the glass
    const std::optional<double> deviation = ConcentricDeviation(layers, b);
    if (!deviation) continue;
    ++result.rays;
    const TracedPath path = TracePath(scene, nullptr, ray, 1e9, {});
    if (path.end == PathEnd::kFailed) {
      ++result.failed;  // reported, not silently wrong
      continue;
    }
    // Expected: the incoming direction turned toward the centre by the deviation.
    const Eigen::Vector3d toward = b > 1e-9 ? Eigen::Vector3d(across / b) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d expected = std::cos(*deviation) * ray.direction + std::sin(*deviation) * toward;
    // The way out passes the centre at b again.
    const double exit_b = (-path.last_origin).cross(path.last_direction).norm();
    const bool ok = path.end == PathEnd::kEscaped && !path.tir && path.bounces == 2 * interfaces &&
                    (path.last_direction - expected).norm() < tolerance && std::abs(exit_b - b) < 100 * tolerance;
    if (!ok) {
      if (result.wrong++ == 0) {
        result.first_wrong = "origin (" + std::to_string(ray.origin.x()) + ", " + std::to_string(ray.origin.y()) + ", " +
                             std::to_string(ray.origin.z()) + ") b " + std::to_string(b) + ": " +
                             std::to_string(path.bounces) + " events (" + DescribePath(scene, path) + "), off by " +
                             std::to_string((path.last_direction - expected).norm()) + " rad";
      }
    }
  }
  return result;
}

// Rays along +y: aimed exactly at every front vertex of the outer sphere, at
// the midpoint of every front edge (shared by two faces), at a grid of
// impact points; plus rays through the centre aimed at vertex and edge
// directions, which then pass exactly through vertices and edges of every
// sphere, on the way in and out.
std::vector<Ray> SweepRays() {
  const mesh::TriMesh unit = mesh::MakeIcosphere(5, 1.0);
  const mesh::TriMesh outer = Sphere(kOuter, false);
  const Eigen::Vector3d d(0, 1, 0);
  std::vector<Ray> rays;
  auto along_y = [&](double x, double z) { rays.push_back(Ray{Eigen::Vector3d(x, -1000, z), d}); };
  const double reach = 0.9 * kOuter;  // beyond, rays graze the glass
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < outer.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = outer.F(f, k), c = outer.F(f, (k + 1) % 3);
      edges.insert({std::min(a, c), std::max(a, c)});
    }
  }
  int kept = 0;
  for (int v = 0; v < outer.NumVertices(); ++v) {
    const Eigen::Vector3d p = outer.V.row(v);
    if (p.y() < 0 && std::hypot(p.x(), p.z()) < reach && (kept++ % 4 == 0)) along_y(p.x(), p.z());
  }
  kept = 0;
  for (const auto& [a, c] : edges) {
    const Eigen::Vector3d m = 0.5 * (outer.V.row(a) + outer.V.row(c)).transpose();
    if (m.y() < 0 && std::hypot(m.x(), m.z()) < reach && (kept++ % 8 == 0)) along_y(m.x(), m.z());
  }
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) along_y(-reach + 2 * reach * (i + 0.5) / 40, -reach + 2 * reach * (j + 0.5) / 40);
  }
  for (int v = 0; v < unit.NumVertices(); v += 37) {
    const Eigen::Vector3d u = unit.V.row(v);
    rays.push_back(Ray{1000 * u, -u});
  }
  kept = 0;
  for (const auto& [a, c] : edges) {
    if (kept++ % 97 != 0) continue;
    const Eigen::Vector3d u = (unit.V.row(a) + unit.V.row(c)).normalized().transpose();
    rays.push_back(Ray{1000 * u, -u});
  }
  return rays;
}

TEST(MediumTracking, ThousandsOfRaysThroughAJarOfWaterBendAsConcentricShellsPredict) {
  const std::vector<Ray> rays = SweepRays();
  ASSERT_GT(rays.size(), 3000u);
  // The meshes approximate the spheres (level-5 icosphere, smoothed hits):
  // 3 mrad allows for that; a missed or doubled interface pair is off by
  // 10-100 mrad, or by the count of events.
  const double tolerance = 3e-3;
  // Water touching the glass (the same vertices), nearly touching (below and
  // near the single-precision resolution) and separated by a thin air layer.
  for (double gap : {0.0, 1e-9, 1e-5, 0.05}) {
    for (bool water_first : {false, true}) {
      const SweepResult r = Sweep(gap, water_first, rays, tolerance);
      SCOPED_TRACE("gap " + std::to_string(gap) + (water_first ? ", water listed first" : ", glass listed first"));
      EXPECT_GT(r.rays, 3000);
      std::fprintf(stderr, "gap %g: %d rays, %d failed\n", gap, r.rays, r.failed);
      EXPECT_EQ(r.wrong, 0) << r.first_wrong;
      EXPECT_LE(r.failed, r.rays / 200) << "paths reported failed";
    }
  }
}

TEST(MediumTracking, AnOpenGlassMeshIsReportedAsFailedNotBentWrongly) {
  // The inner surface of the shell is missing: a ray would leave the optics
  // from inside the glass. Counting crossings would call it air and go on.
  OpticalElement open = Element("glass", kGlass, Sphere(kOuter, false));
  open.mesh.F.conservativeResize(open.mesh.NumFaces() / 2, 3);  // half a sphere: a bowl
  const OpticsScene scene({open});
  int failed = 0, escaped_from_glass = 0;
  for (int i = 0; i < 50; ++i) {
    const Ray ray{Eigen::Vector3d(-30 + 1.2 * i, -1000, 0.37), Eigen::Vector3d(0, 1, 0)};
    const TracedPath path = TracePath(scene, nullptr, ray, 1e9, {});
    failed += path.end == PathEnd::kFailed;
    escaped_from_glass += path.end == PathEnd::kEscaped && path.bounces % 2 == 1;
  }
  EXPECT_GT(failed, 0);
  EXPECT_EQ(escaped_from_glass, 0);
}

TEST(MediumTracking, ContainmentIsDecidedByProbesThatAvoidEdges) {
  const OpticsScene scene({GlassShell()});
  // In the wall, in the hollow, outside; and exactly at a vertex direction
  // (probes from there start on no surface, but may run near edges).
  const Eigen::Vector3d v = Sphere(1.0, false).V.row(7);
  EXPECT_EQ(scene.Contains(0, 57.5 * v), std::optional<bool>(true));
  EXPECT_EQ(scene.Contains(0, 20 * v), std::optional<bool>(false));
  EXPECT_EQ(scene.Contains(0, 80 * v), std::optional<bool>(false));
  EXPECT_EQ(scene.MediumAt(57.5 * v), std::optional<int>(0));
  EXPECT_EQ(scene.MediumAt(Eigen::Vector3d::Zero()), std::optional<int>(-1));
  // A point on the surface itself is undecidable, not guessed.
  EXPECT_EQ(scene.Contains(0, Eigen::Vector3d(Sphere(kOuter, false).V.row(7))), std::nullopt);
  // ... and so is the medium there (MediumAt answers through an int code internally).
  EXPECT_EQ(scene.MediumAt(Eigen::Vector3d(Sphere(kOuter, false).V.row(7))), std::nullopt);
}

TEST(MediumTracking, AMirrorOnlySceneIsAirEverywhere) {
  // The same closed sphere as a mirror: no dielectric, so inside it is air too.
  OpticalElement mirror = Element("mirror", 1.0, Sphere(kOuter, false));
  mirror.material = Material::kMirror;
  const OpticsScene scene({mirror});
  const Eigen::Vector3d v = Sphere(1.0, false).V.row(7);
  EXPECT_EQ(scene.MediumAt(Eigen::Vector3d::Zero()), std::optional<int>(-1));
  EXPECT_EQ(scene.MediumAt(kOuter * v), std::optional<int>(-1));
  EXPECT_EQ(scene.MediumAt(1000 * v), std::optional<int>(-1));
}

}  // namespace
}  // namespace anamorph::optics
