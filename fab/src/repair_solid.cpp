#include "anamorph/fab/repair_solid.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <tuple>
#include <cmath>
#include <map>
#include <sstream>

#include "anamorph/fab/alpha_wrap.h"
#include "anamorph/fab/distance.h"
#include "anamorph/fab/measure.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "cgal_mesh.h"
#include "anamorph/mesh/analyse_edges.h"

namespace anamorph::fab {

namespace PMP = CGAL::Polygon_mesh_processing;
using internal::SurfaceMesh;

void RepairOptions::Check() const {
  if (!(tolerance_mm > 0.0)) throw Error("repair.tolerance_mm = " + Str(tolerance_mm) + ": must be > 0");
  if (!(max_hole_mm >= 0.0)) throw Error("repair.max_hole_mm = " + Str(max_hole_mm) + ": must be >= 0");
  if (!(min_component_fraction >= 0.0 && min_component_fraction < 1.0)) {
    throw Error("repair.min_component_fraction = " + Str(min_component_fraction) + ": must be in [0, 1)");
  }
  if (alpha_wrap_attempts < 1) {
    throw Error("repair.alpha_wrap_attempts = " + std::to_string(alpha_wrap_attempts) + ": must be >= 1");
  }
}

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Removes the components of `mesh` whose area is below `fraction` of the total.
mesh::TriMesh DropSmallComponents(const mesh::TriMesh& mesh, double fraction, int* removed) {
  const mesh::EdgeTopology topology = mesh::AnalyseEdges(mesh.F, mesh.NumVertices());
  std::vector<double> area(topology.components, 0.0);
  double total = 0.0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double s = 0.5 * (b - a).cross(c - a).norm();
    area[topology.face_component[f]] += s;
    total += s;
  }
  std::vector<char> keep(topology.components, 1);
  *removed = 0;
  for (int c = 0; c < topology.components; ++c) {
    if (area[c] < fraction * total) {
      keep[c] = 0;
      ++*removed;
    }
  }
  if (*removed == 0) return mesh;
  mesh::TriMesh out;
  out.V = mesh.V;
  out.F.resize(mesh.NumFaces(), 3);
  int n = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f)
    if (keep[topology.face_component[f]]) out.F.row(n++) = mesh.F.row(f);
  out.F.conservativeResize(n, 3);
  // Drop the vertices no face uses any more.
  std::vector<int> index(mesh.NumVertices(), -1);
  int next = 0;
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k)
      if (index[out.F(f, k)] < 0) index[out.F(f, k)] = next++;
  mesh::TriMesh compact;
  compact.V.resize(next, 3);
  for (int v = 0; v < mesh.NumVertices(); ++v)
    if (index[v] >= 0) compact.V.row(index[v]) = mesh.V.row(v);
  compact.F = out.F;
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) compact.F(f, k) = index[out.F(f, k)];
  return compact;
}

// Largest distance from a sample of `from` to the surface `to`.
double OneSided(const mesh::TriMesh& from, const mesh::TriMesh& to, const SamplingOptions& sampling) {
  const std::vector<double> d = DistancesToSurface(SampleSurface(from, sampling), to);
  return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
}

}  // namespace

namespace internal {

std::size_t RemoveDegenerateFaces(SurfaceMesh& sm) {
  const std::size_t before = sm.number_of_faces();
  PMP::remove_degenerate_faces(sm);
  sm.collect_garbage();
  return before - sm.number_of_faces();
}

}  // namespace internal

namespace {

// Step 5: the holes whose border fits in a box of diagonal max_hole,
// triangulated, refined to the surrounding density and faired (biharmonic)
// so the patch continues the surface's curvature.
void FillSmallHoles(double max_hole, SurfaceMesh& sm, RepairSummary* out) {
  const auto start = Clock::now();
  std::vector<SurfaceMesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(sm, std::back_inserter(borders));
  int filled = 0, left = 0, flat = 0;
  for (SurfaceMesh::Halfedge_index h : borders) {
    CGAL::Bbox_3 box;
    for (SurfaceMesh::Halfedge_index e : CGAL::halfedges_around_face(h, sm)) box += sm.point(sm.target(e)).bbox();
    const double size = std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                                  CGAL::square(box.zmax() - box.zmin()));
    if (size > max_hole) {
      ++left;
      continue;
    }
    std::vector<SurfaceMesh::Face_index> new_faces;
    std::vector<SurfaceMesh::Vertex_index> new_vertices;
    const bool faired = std::get<0>(PMP::triangulate_refine_and_fair_hole(
        sm, h, std::back_inserter(new_faces), std::back_inserter(new_vertices)));
    if (new_faces.empty()) ++left; else ++filled;
    if (!new_faces.empty() && !faired) ++flat;
  }
  std::string detail = std::to_string(filled) + " holes filled";
  if (flat > 0) detail += " (" + std::to_string(flat) + " without fairing)";
  if (left > 0) {
    detail += ", " + std::to_string(left) + " left open";
    out->warnings.push_back(std::to_string(left) + " holes larger than " + Str(max_hole) +
                            " mm (repair.max_hole_mm) were not filled");
  }
  out->steps.push_back({"holes", detail, Since(start)});
}

// The alpha-wrap fallback: wraps tried, halving alpha and offset, until
// one keeps within the tolerance of the input (the last one otherwise).
mesh::TriMesh AlphaWrapFallback(const mesh::TriMesh& input, const mesh::TriMesh& current, const RepairOptions& options,
                                const SamplingOptions& sampling, RepairSummary* out) {
  // Wrap the best mesh so far: its holes are filled, so the wrap does not
  // slip inside through them.
  AlphaWrapOptions wrap;
  wrap.alpha_mm = 4.0 * options.tolerance_mm;
  wrap.offset_mm = options.tolerance_mm / 3.0;
  for (int attempt = 0; attempt < options.alpha_wrap_attempts; ++attempt) {
    const auto start = Clock::now();
    mesh::TriMesh wrapped = AlphaWrap(current.NumFaces() > 0 ? current : input, wrap);
    const double seconds = Since(start);
    const double hausdorff = std::max(OneSided(input, wrapped, sampling), OneSided(wrapped, current, sampling));
    std::ostringstream detail;
    detail << "alpha " << wrap.alpha_mm << " mm, offset " << wrap.offset_mm << " mm: " << wrapped.NumFaces()
           << " triangles, Hausdorff " << hausdorff << " mm";
    out->steps.push_back({"alpha_wrap", detail.str(), seconds});
    out->alpha_wrapped = true;
    out->alpha_mm = wrap.alpha_mm;
    out->offset_mm = wrap.offset_mm;
    out->alpha_wrap_seconds += seconds;
    out->hausdorff_mm = hausdorff;
    if (hausdorff <= options.tolerance_mm || attempt + 1 == options.alpha_wrap_attempts) return wrapped;
    wrap.alpha_mm *= 0.5;
    wrap.offset_mm *= 0.5;
  }
  return current;
}

// Where a resolved surface touches itself at a point, the vertex there was
// split into one per fan; each copy moves `gap` towards its own fan, so the
// shells no longer share a point (a gap far below any casting detail).
void SeparateTouchingFans(double gap, mesh::TriMesh& m) {
  std::map<std::array<double, 3>, std::vector<int>> at;
  for (int v = 0; v < m.NumVertices(); ++v) at[{m.V(v, 0), m.V(v, 1), m.V(v, 2)}].push_back(v);
  std::vector<Eigen::Vector3d> towards(m.NumVertices(), Eigen::Vector3d::Zero());
  std::vector<int> count(m.NumVertices(), 0);
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d centre = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3;
    for (int k = 0; k < 3; ++k) towards[m.F(f, k)] += centre, ++count[m.F(f, k)];
  }
  for (const auto& [point, copies] : at) {
    if (copies.size() < 2) continue;
    for (int v : copies) {
      if (count[v] == 0) continue;
      const Eigen::Vector3d direction = towards[v] / count[v] - m.V.row(v).transpose();
      if (direction.norm() > 0) m.V.row(v) += gap * direction.normalized().transpose();
    }
  }
}

// Input samples farther than `tolerance` from the result that lie outside
// it: surface the cut lost, not folds inside the solid.
int LostOutside(const mesh::TriMesh& input, const mesh::TriMesh& result, double tolerance) {
  SamplingOptions sampling;
  sampling.spacing_mm = tolerance;
  sampling.max_samples = 500'000;
  const mesh::Vertices samples = SampleSurface(input, sampling);
  const std::vector<double> distance = DistancesToSurface(samples, result);
  const SurfaceMesh sm = internal::ToSurfaceMesh(result);
  const CGAL::Side_of_triangle_mesh<SurfaceMesh, internal::Kernel> side(sm);
  int lost = 0;
  for (int i = 0; i < samples.rows(); ++i) {
    if (distance[i] <= tolerance) continue;
    lost += side(internal::Point(samples(i, 0), samples(i, 1), samples(i, 2))) != CGAL::ON_BOUNDED_SIDE;
  }
  return lost;
}

// Step 7: a closed surface that passes through itself (a sculpture whose
// deformation folds) is cut along its crossings and the parts inside are
// removed (CGAL's autorefinement), keeping the surface that bounds the
// solid: exact, where a wrap would move the whole surface. Returns whether
// `current` became a valid solid's surface.
bool ResolveSelfIntersections(const SolidCheck& check, double tolerance, mesh::TriMesh& current, RepairSummary* out) {
  const auto start = Clock::now();
  SurfaceMesh sm = internal::ToSurfaceMesh(current);
  const bool fixed = PMP::experimental::autorefine_and_remove_self_intersections(sm);
  const std::size_t touching = PMP::duplicate_non_manifold_vertices(sm);
  mesh::TriMesh resolved = internal::FromSurfaceMesh(sm);
  if (touching > 0) SeparateTouchingFans(1e-3 * tolerance, resolved);
  const SolidCheck after = ValidateSolid(resolved, {}, "resolved mesh");
  const bool valid = fixed && after.closed && after.manifold && !after.self_intersecting && after.degenerate_faces == 0;
  // Only what lies inside the solid may go (a flap folded outward must stay).
  const int lost = valid ? LostOutside(current, resolved, tolerance) : 0;
  const bool solid = valid && lost == 0;
  std::ostringstream detail;
  detail << check.self_intersections << " pairs of crossing faces cut, the parts inside removed";
  if (touching > 0) detail << ", " << touching << " points where the surface touches itself split";
  if (lost > 0) detail << "; rejected: " << lost << " samples of the input farther than the tolerance lie outside the result";
  if (solid) {
    out->self_intersections_resolved = true;
    out->inside_area_removed_mm2 = std::max(0.0, SurfaceArea(current) - SurfaceArea(resolved));
    detail << "; " << out->inside_area_removed_mm2 << " mm2 of surface inside the solid removed";
  }
  if (!valid) detail << "; not a valid solid after it (" << after.self_intersections << " crossing pairs left)";
  out->steps.push_back({"self_intersections", detail.str(), Since(start)});
  if (solid) current = std::move(resolved);
  return solid;
}

}  // namespace

mesh::TriMesh RepairSolid(const mesh::TriMesh& input, const RepairOptions& options, RepairSummary* summary) {
  options.Check();
  RepairSummary local;
  RepairSummary& out = summary ? *summary : local;
  out = RepairSummary{};
  const SolidCheck before = ValidateSolid(input, {}, "repair input");
  if (before.IsSolid()) return input;
  const double diagonal = mesh::BoundingBox(input.V).diagonal().norm();

  // 1. Soup: merge duplicate points, drop degenerate and duplicate polygons.
  auto start = Clock::now();
  internal::Soup soup = internal::ToSoup(input);
  const std::size_t points_before = soup.points.size(), polygons_before = soup.polygons.size();
  PMP::repair_polygon_soup(soup.points, soup.polygons);
  {
    std::ostringstream detail;
    detail << "points " << points_before << " -> " << soup.points.size() << ", triangles " << polygons_before
           << " -> " << soup.polygons.size();
    out.steps.push_back({"soup", detail.str(), Since(start)});
  }
  if (soup.polygons.empty()) throw Error("repair: no usable triangle left after removing degenerate faces");

  // 2. Orientation: consistent winding, non-manifold vertices split apart.
  start = Clock::now();
  SurfaceMesh sm;
  const std::size_t duplicated = internal::OrientedSurfaceMesh(soup, sm);
  out.steps.push_back({"orient", std::to_string(duplicated) + " non-manifold vertices duplicated", Since(start)});

  // 3. Stitch borders that meet geometrically.
  start = Clock::now();
  const std::size_t stitched = PMP::stitch_borders(sm);
  out.steps.push_back({"stitch", std::to_string(stitched) + " border edge pairs stitched", Since(start)});

  // 4. Degenerate faces left by stitching.
  start = Clock::now();
  const std::size_t degenerate = internal::RemoveDegenerateFaces(sm);
  out.steps.push_back({"degenerate", std::to_string(degenerate) + " faces removed", Since(start)});

  // 5. Small holes.
  FillSmallHoles(options.max_hole_mm > 0.0 ? options.max_hole_mm : 0.1 * diagonal, sm, &out);

  // 6. Loose debris.
  start = Clock::now();
  int removed = 0;
  mesh::TriMesh current = DropSmallComponents(internal::FromSurfaceMesh(sm), options.min_component_fraction, &removed);
  out.steps.push_back({"components", std::to_string(removed) + " components below " +
                                         Str(options.min_component_fraction * 100.0) + " % of the area removed",
                       Since(start)});

  SolidCheck check = ValidateSolid(current, {}, "repaired mesh");
  if (check.closed && check.manifold && check.oriented && check.self_intersecting &&
      ResolveSelfIntersections(check, options.tolerance_mm, current, &out)) {
    check = ValidateSolid(current, {}, "repaired mesh");
  }

  // 8. Orientation so that the shells bound a volume (outer outward, cavities inward).
  if (check.closed && check.manifold && check.oriented && !check.self_intersecting && !check.bounds_volume &&
      check.degenerate_faces == 0) {
    start = Clock::now();
    SurfaceMesh oriented = internal::ToSurfaceMesh(current);
    PMP::orient_to_bound_a_volume(oriented);
    current = internal::FromSurfaceMesh(oriented);
    out.steps.push_back({"orient_volume", "shells oriented to bound a volume", Since(start)});
    check = ValidateSolid(current, {}, "repaired mesh");
  }

  SamplingOptions sampling;
  sampling.spacing_mm = options.tolerance_mm / 3.0;
  if (!check.IsSolid()) {
    if (!options.alpha_wrap) {
      std::string problems;
      for (const std::string& p : check.Problems()) problems += "; " + p;
      throw Error("repair: the cheap repairs leave no valid solid" + problems +
                  "; allow the alpha-wrap fallback or repair the mesh in a modelling tool");
    }
    current = AlphaWrapFallback(input, current, options, sampling, &out);
    check = ValidateSolid(current, {}, "alpha-wrapped mesh");
    if (!check.IsSolid()) {
      std::string problems;
      for (const std::string& p : check.Problems()) problems += "; " + p;
      out.warnings.push_back("the alpha wrap is not a valid solid" + problems);
    }
  } else if (out.self_intersections_resolved) {
    // The folds inside are gone by design; what is left must lie on the input.
    out.hausdorff_mm = OneSided(current, input, sampling);
  } else {
    // The result is the reference itself, so only the input side counts.
    out.hausdorff_mm = OneSided(input, current, sampling);
  }
  if (out.hausdorff_mm > options.tolerance_mm) {
    std::ostringstream warning;
    warning << "repair moved the surface by up to " << out.hausdorff_mm << " mm (Hausdorff), more than the tolerance "
            << options.tolerance_mm << " mm";
    out.warnings.push_back(warning.str());
  }
  return current;
}

}  // namespace anamorph::fab
