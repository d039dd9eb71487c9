#include "anamorph/mesh/primitives.h"

#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/vertex_normals.h"

namespace anamorph::mesh {
namespace {

TriMesh FromLists(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3i>& faces) {
  TriMesh mesh;
  mesh.V.resize(static_cast<int>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) mesh.V.row(static_cast<int>(i)) = points[i].transpose();
  mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) mesh.F.row(static_cast<int>(i)) = faces[i].transpose();
  return mesh;
}

}  // namespace

TriMesh MakeIcosphere(int subdivisions, double radius) {
  if (subdivisions < 0 || subdivisions > 9) throw Error("icosphere subdivisions = " + std::to_string(subdivisions) + ": must be in 0..9");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : points) p.normalize();
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      points.push_back((points[a] + points[b]).normalized());
      const int index = static_cast<int>(points.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Eigen::Vector3i> finer;
    finer.reserve(faces.size() * 4);
    for (const auto& f : faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces.swap(finer);
  }
  TriMesh mesh = FromLists(points, faces);
  mesh.N = mesh.V;
  mesh.V *= radius;
  return mesh;
}

TriMesh MakeUvSphere(int rings, int segments, double radius) {
  if (rings < 2 || segments < 3) throw Error("uv sphere needs rings >= 2 and segments >= 3");
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3i> faces;
  points.push_back({0, 0, 1});
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      points.push_back({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  points.push_back({0, 0, -1});
  const int south = static_cast<int>(points.size()) - 1;
  auto ring_vertex = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) faces.push_back({0, ring_vertex(1, s), ring_vertex(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = ring_vertex(r, s), b = ring_vertex(r, s + 1), c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
      faces.push_back({a, c, d});
      faces.push_back({a, d, b});
    }
  }
  for (int s = 0; s < segments; ++s) faces.push_back({south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s)});
  TriMesh mesh = FromLists(points, faces);
  mesh.N = mesh.V;
  mesh.V *= radius;
  return mesh;
}

TriMesh MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if (!((hi - lo).minCoeff() > 0.0)) throw Error("box: hi must exceed lo on every axis");
  TriMesh out;
  out.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    out.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  }
  out.F.resize(12, 3);
  out.F << 0, 2, 3, 0, 3, 1,  // z = lo
      4, 5, 7, 4, 7, 6,       // z = hi
      0, 1, 5, 0, 5, 4,       // y = lo
      2, 6, 7, 2, 7, 3,       // y = hi
      0, 4, 6, 0, 6, 2,       // x = lo
      1, 3, 7, 1, 7, 5;       // x = hi
  return out;
}

void TorusKnotOptions::Check() const {
  auto fail = [](const std::string& rule) { throw Error("torus_knot." + rule); };
  if (p < 1) fail("p = " + std::to_string(p) + ": must be >= 1");
  if (q < 1) fail("q = " + std::to_string(q) + ": must be >= 1");
  if (!(radius > 0)) fail("radius = " + Str(radius) + ": must be > 0");
  if (!(tube_radius > 0 && tube_radius < radius)) fail("tube_radius = " + Str(tube_radius) + ": must be in (0, radius)");
  if (segments < 8) fail("segments = " + std::to_string(segments) + ": must be >= 8");
  if (sides < 3) fail("sides = " + std::to_string(sides) + ": must be >= 3");
}

TriMesh MakeTorusKnot(const TorusKnotOptions& o) {
  o.Check();
  // Centre line on a torus with major radius R and minor radius R/2.
  auto centre = [&](double u) {
    const double r = o.radius * (1.0 + 0.5 * std::cos(o.q * u));
    return Eigen::Vector3d(r * std::cos(o.p * u), r * std::sin(o.p * u), 0.5 * o.radius * std::sin(o.q * u));
  };
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<size_t>(o.segments) * o.sides);
  for (int i = 0; i < o.segments; ++i) {
    const double u = 2 * M_PI * i / o.segments, du = 1e-4;
    const Eigen::Vector3d c = centre(u);
    const Eigen::Vector3d tangent = (centre(u + du) - centre(u - du)).normalized();
    // Frame from the curvature direction (the knot's curvature never vanishes).
    const Eigen::Vector3d accel = centre(u + du) - 2 * c + centre(u - du);
    const Eigen::Vector3d normal = (accel - accel.dot(tangent) * tangent).normalized();
    const Eigen::Vector3d binormal = tangent.cross(normal);
    for (int j = 0; j < o.sides; ++j) {
      const double v = 2 * M_PI * j / o.sides;
      points.push_back(c + o.tube_radius * (std::cos(v) * normal + std::sin(v) * binormal));
    }
  }
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(static_cast<size_t>(o.segments) * o.sides * 2);
  auto index = [&](int i, int j) { return (i % o.segments) * o.sides + (j % o.sides); };
  for (int i = 0; i < o.segments; ++i) {
    for (int j = 0; j < o.sides; ++j) {
      const int a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
      faces.push_back({a, b, c});
      faces.push_back({a, c, d});
    }
  }
  TriMesh mesh = FromLists(points, faces);
  // (tangent, normal, binormal) is right-handed, so the winding above faces
  // inward or outward depending on the curve; check and fix rather than assume.
  if (SignedVolume(mesh.V, mesh.F) < 0) mesh.F.col(1).swap(mesh.F.col(2));
  mesh.N = VertexNormals(mesh.V, mesh.F);
  return mesh;
}

}  // namespace anamorph::mesh
