#include "anamorph/fab/hollow.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <cmath>
#include <mutex>
#include <sstream>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/analyse_edges.h"

namespace anamorph::fab {

void HollowOptions::Check() const {
  if (!(wall_mm > 0.0)) throw Error("hollow.wall_mm = " + Str(wall_mm) + ": must be > 0");
  if (!(voxel_mm >= 0.0)) throw Error("hollow.voxel_mm = " + Str(voxel_mm) + ": must be >= 0 (0 = wall/4)");
  if (voxel_mm > wall_mm / 2.0) {
    throw Error("hollow.voxel_mm = " + Str(voxel_mm) + ": must be <= wall_mm / 2 = " +
                Str(wall_mm / 2.0) + " to resolve the wall");
  }
  if (!(min_cavity_mm3 >= 0.0)) throw Error("hollow.min_cavity_mm3 = " + Str(min_cavity_mm3) + ": must be >= 0");
}

namespace {

void InitialiseOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// The signed distance to `solid` (moved by -centre, so float coordinates
// keep their precision) on a grid of `voxel`, to just past depth wall_mm.
openvdb::FloatGrid::Ptr SignedDistance(const mesh::TriMesh& solid, const Eigen::RowVector3d& centre, double voxel, double wall_mm) {
  std::vector<openvdb::Vec3s> points(solid.NumVertices());
  for (int v = 0; v < solid.NumVertices(); ++v) {
    const Eigen::RowVector3d p = solid.V.row(v) - centre;
    points[v] = openvdb::Vec3s(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  std::vector<openvdb::Vec3I> triangles(solid.NumFaces());
  for (int f = 0; f < solid.NumFaces(); ++f) {
    triangles[f] = openvdb::Vec3I(solid.F(f, 0), solid.F(f, 1), solid.F(f, 2));
  }
  const std::vector<openvdb::Vec4I> no_quads;
  auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  // Only the level set at -wall is meshed, so the band reaches just past it
  // (a cell crossing it has corners within a voxel of it) and barely outside:
  // every band voxel costs closest-triangle searches. Wider bands give the
  // same cavity.
  const float interior_band = static_cast<float>(wall_mm / voxel + 1.5);
  return openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(
      *transform, points, triangles, no_quads, 1.0f, interior_band);
}

// The triangulated level set at `level` of the distance field, moved back by +centre.
mesh::TriMesh LevelSurface(const openvdb::FloatGrid& sdf, double level, const Eigen::RowVector3d& centre) {
  std::vector<openvdb::Vec3s> cavity_points;
  std::vector<openvdb::Vec3I> cavity_triangles;
  std::vector<openvdb::Vec4I> cavity_quads;
  openvdb::tools::volumeToMesh(sdf, cavity_points, cavity_triangles, cavity_quads, level, 0.0, true);

  mesh::TriMesh cavity;
  cavity.V.resize(static_cast<Eigen::Index>(cavity_points.size()), 3);
  for (std::size_t i = 0; i < cavity_points.size(); ++i) {
    const auto& p = cavity_points[i];
    cavity.V.row(static_cast<Eigen::Index>(i)) = Eigen::RowVector3d(p.x(), p.y(), p.z()) + centre;
  }
  cavity.F.resize(static_cast<Eigen::Index>(cavity_triangles.size() + 2 * cavity_quads.size()), 3);
  Eigen::Index f = 0;
  for (const auto& t : cavity_triangles) cavity.F.row(f++) << t[0], t[1], t[2];
  for (const auto& q : cavity_quads) {
    // Split along the shorter diagonal.
    const double d02 = (cavity.V.row(q[0]) - cavity.V.row(q[2])).squaredNorm();
    const double d13 = (cavity.V.row(q[1]) - cavity.V.row(q[3])).squaredNorm();
    if (d02 <= d13) {
      cavity.F.row(f++) << q[0], q[1], q[2];
      cavity.F.row(f++) << q[0], q[2], q[3];
    } else {
      cavity.F.row(f++) << q[0], q[1], q[3];
      cavity.F.row(f++) << q[1], q[2], q[3];
    }
  }
  return cavity;
}

// The cavity's components of at least min_cavity mm^3, each wound towards
// its void (negative signed volume as part of the shell) and with its own
// vertices only, into out->cavity.
void KeepLargeCavities(const mesh::TriMesh& cavity, double min_cavity, double wall_mm, HollowResult* out) {
  const mesh::EdgeTopology parts = mesh::AnalyseEdges(cavity.F, cavity.NumVertices());
  std::vector<double> volume(parts.components, 0.0);
  for (Eigen::Index i = 0; i < cavity.F.rows(); ++i) {
    const Eigen::Vector3d a = cavity.V.row(cavity.F(i, 0)), b = cavity.V.row(cavity.F(i, 1)), c = cavity.V.row(cavity.F(i, 2));
    volume[parts.face_component[i]] += a.dot(b.cross(c)) / 6.0;
  }
  mesh::Faces kept(cavity.F.rows(), 3);
  Eigen::Index n = 0;
  std::vector<char> keep(parts.components, 0);
  for (int c = 0; c < parts.components; ++c) {
    keep[c] = std::abs(volume[c]) >= min_cavity;
    if (keep[c]) ++out->cavities; else ++out->dropped_cavities;
  }
  for (Eigen::Index i = 0; i < cavity.F.rows(); ++i) {
    const int c = parts.face_component[i];
    if (!keep[c]) continue;
    kept.row(n) = cavity.F.row(i);
    if (volume[c] > 0.0) std::swap(kept(n, 1), kept(n, 2));
    ++n;
  }
  kept.conservativeResize(n, 3);
  if (out->dropped_cavities > 0) {
    out->warnings.push_back(std::to_string(out->dropped_cavities) + " cavities smaller than " + Str(min_cavity) +
                            " mm^3 left solid");
  }
  if (out->cavities == 0) {
    throw Error("hollow.wall_mm = " + Str(wall_mm) +
                ": leaves no cavity larger than " + Str(min_cavity) +
                " mm^3; use a thinner wall or cast the part solid (--wall 0)");
  }
  // Compact the vertices of the kept faces.
  std::vector<int> index(cavity.NumVertices(), -1);
  int next = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (index[kept(i, k)] < 0) index[kept(i, k)] = next++;
  out->cavity.V.resize(next, 3);
  for (int v = 0; v < cavity.NumVertices(); ++v)
    if (index[v] >= 0) out->cavity.V.row(index[v]) = cavity.V.row(v);
  out->cavity.F = kept;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out->cavity.F(i, k) = index[kept(i, k)];
}

}  // namespace

HollowResult Hollow(const mesh::TriMesh& solid, const HollowOptions& options) {
  options.Check();
  const mesh::EdgeTopology topology = mesh::AnalyseEdges(solid.F, solid.NumVertices());
  if (topology.border_edges > 0 || topology.non_manifold_edges > 0) {
    throw Error("hollow: the mesh is not closed (" + std::to_string(topology.border_edges) + " border edges, " +
                std::to_string(topology.non_manifold_edges) +
                " non-manifold edges); repair it first (anamorph fab repairs unless told not to)");
  }
  InitialiseOpenVdb();
  HollowResult out;
  out.voxel_mm = options.Voxel();
  const Eigen::RowVector3d centre = 0.5 * (solid.V.colwise().minCoeff() + solid.V.colwise().maxCoeff());
  const openvdb::FloatGrid::Ptr sdf = SignedDistance(solid, centre, out.voxel_mm, options.wall_mm);
  float lowest = 0.0f;
  for (auto it = sdf->cbeginValueOn(); it; ++it) lowest = std::min(lowest, *it);
  out.deepest_mm = -lowest;
  if (out.deepest_mm <= options.wall_mm) {
    std::ostringstream message;
    message << "hollow.wall_mm = " << options.wall_mm << ": larger than the part allows; its deepest interior point is "
            << out.deepest_mm << " mm from the surface, so the wall must be well below that (or cast it solid with --wall 0)";
    throw Error(message.str());
  }

  const double min_cavity = options.min_cavity_mm3 > 0.0 ? options.min_cavity_mm3 : std::pow(2.0 * options.wall_mm, 3);
  KeepLargeCavities(LevelSurface(*sdf, -options.wall_mm, centre), min_cavity, options.wall_mm, &out);
  out.outer.V = solid.V;
  out.outer.F = solid.F;
  out.shell.V.resize(out.outer.NumVertices() + out.cavity.NumVertices(), 3);
  out.shell.V << out.outer.V, out.cavity.V;
  out.shell.F.resize(out.outer.NumFaces() + out.cavity.NumFaces(), 3);
  out.shell.F << out.outer.F, (out.cavity.F.array() + out.outer.NumVertices()).matrix();
  return out;
}

}  // namespace anamorph::fab
