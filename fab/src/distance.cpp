#include "anamorph/fab/distance.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"
#include "cgal_mesh.h"

namespace anamorph::fab {

using internal::Kernel;
using Triangle = Kernel::Triangle_3;
using Triangles = std::vector<Triangle>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

void SamplingOptions::Check() const {
  if (!(spacing_mm > 0.0)) throw Error("sampling.spacing_mm = " + Str(spacing_mm) + ": must be > 0");
  if (max_samples < 1) throw Error("sampling.max_samples = " + std::to_string(max_samples) + ": must be >= 1");
}

mesh::Vertices SampleSurface(const mesh::TriMesh& mesh, const SamplingOptions& options) {
  options.Check();
  // Grid divisions of a face for a given spacing, and the total they give.
  auto divisions = [&](int f, double spacing) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    return std::max(1, static_cast<int>(std::ceil(longest / spacing)));
  };
  double spacing = options.spacing_mm;
  long long total = 0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    total = mesh.NumVertices();
    for (int f = 0; f < mesh.NumFaces() && total <= options.max_samples; ++f) {
      const long long n = divisions(f, spacing);
      total += (n - 1) * (n - 2) / 2 + 1;  // interior grid points plus the centroid
    }
    if (total <= options.max_samples) break;
    spacing *= 1.5;
  }
  mesh::Vertices out(static_cast<Eigen::Index>(total), 3);
  Eigen::Index next = 0;
  for (int v = 0; v < mesh.NumVertices(); ++v) out.row(next++) = mesh.V.row(v);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const int n = divisions(f, spacing);
    if (next < out.rows()) out.row(next++) = (a + b + c) / 3.0;
    for (int i = 1; i < n; ++i) {
      for (int j = 1; i + j < n; ++j) {
        if (next >= out.rows()) break;
        out.row(next++) = a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
      }
    }
  }
  out.conservativeResize(next, 3);
  return out;
}

namespace {

Triangles ToTriangles(const mesh::TriMesh& mesh) {
  Triangles triangles;
  triangles.reserve(mesh.NumFaces());
  auto point = [&](int v) { return internal::Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)); };
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    Triangle t(point(mesh.F(f, 0)), point(mesh.F(f, 1)), point(mesh.F(f, 2)));
    if (!t.is_degenerate()) triangles.push_back(t);
  }
  return triangles;
}

}  // namespace

std::vector<double> DistancesToSurface(const mesh::Vertices& points, const mesh::TriMesh& surface) {
  const Triangles triangles = ToTriangles(surface);
  if (triangles.empty()) throw Error("distance: the target surface has no non-degenerate triangles");
  Tree tree(triangles.begin(), triangles.end());
  // Samples come in surface order, so the previous answer is a close hint
  // for the next query: no k-d tree of hints to build (a sequential step).
  tree.do_not_accelerate_distance_queries();
  tree.build();
  std::vector<double> out(static_cast<std::size_t>(points.rows()));
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, points.rows(), 1024),
                    [&](const tbb::blocked_range<Eigen::Index>& range) {
                      internal::Point hint = triangles.front()[0];
                      for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
                        const internal::Point p(points(i, 0), points(i, 1), points(i, 2));
                        hint = tree.closest_point(p, hint);
                        out[static_cast<std::size_t>(i)] = std::sqrt(CGAL::squared_distance(p, hint));
                      }
                    });
  return out;
}

double HausdorffDistance(const mesh::TriMesh& a, const mesh::TriMesh& b, const SamplingOptions& options) {
  auto one_sided = [&](const mesh::TriMesh& from, const mesh::TriMesh& to) {
    const std::vector<double> d = DistancesToSurface(SampleSurface(from, options), to);
    return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
  };
  return std::max(one_sided(a, b), one_sided(b, a));
}

}  // namespace anamorph::fab
