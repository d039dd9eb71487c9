#include "anamorph/scan/mirror_mesh.h"

#include <cmath>
#include <vector>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {

void MirrorMeshOptions::Check() const {
  if (!(resolution_mm > 0)) throw Error("mesh.resolution_mm = " + std::to_string(resolution_mm) + ": must be > 0");
}

namespace {

// Round aperture: concentric rings, ring i with 6 i vertices.
void DiskGrid(const SurfaceModel& model, const MirrorMeshOptions& options, Eigen::MatrixX2d* xy_out,
              std::vector<Eigen::Vector3i>* faces_out) {
  const double ra = model.aperture_radius;
  const int rings = std::max(1, static_cast<int>(std::ceil(ra / options.resolution_mm)));
  if (rings > 5000)
    throw Error("mesh.resolution_mm = " + std::to_string(options.resolution_mm) + ": gives " +
                std::to_string(rings) + " rings over a " + std::to_string(2 * ra) +
                " mm aperture; use a coarser resolution");
  // Vertex rings: ring i has max(1, 6 i) vertices at radius ra * i / rings.
  std::vector<int> first(rings + 2, 0);
  for (int i = 0; i <= rings; ++i) first[i + 1] = first[i] + (i == 0 ? 1 : 6 * i);
  const int nv = first[rings + 1];
  Eigen::MatrixX2d xy(nv, 2);
  for (int i = 0; i <= rings; ++i) {
    const int n = i == 0 ? 1 : 6 * i;
    const double r = ra * i / rings;
    for (int k = 0; k < n; ++k) {
      const double phi = 2 * M_PI * k / n;
      xy.row(first[i] + k) << model.xc + r * std::cos(phi), model.yc + r * std::sin(phi);
    }
  }
  std::vector<Eigen::Vector3i>& faces = *faces_out;
  auto add = [&](int a, int b, int c) {
    const Eigen::Vector2d p = xy.row(a), q = xy.row(b), s = xy.row(c);
    const double area = (q - p).x() * (s - p).y() - (q - p).y() * (s - p).x();
    faces.push_back(area >= 0 ? Eigen::Vector3i(a, b, c) : Eigen::Vector3i(a, c, b));
  };
  for (int i = 1; i <= rings; ++i) {
    const int n_in = i == 1 ? 1 : 6 * (i - 1), n_out = 6 * i;
    if (i == 1) {
      for (int k = 0; k < n_out; ++k) add(0, first[1] + k, first[1] + (k + 1) % n_out);
      continue;
    }
    int a = 0, b = 0;
    while (a < n_in || b < n_out) {
      // Advance the ring whose next vertex comes first in angle.
      const double next_in = (a + 1.0) / n_in, next_out = (b + 1.0) / n_out;
      const int ia = first[i - 1] + a % n_in, ib = first[i] + b % n_out;
      if (b < n_out && (a >= n_in || next_out <= next_in)) {
        add(ia, ib, first[i] + (b + 1) % n_out);
        ++b;
      } else {
        add(ia, ib, first[i - 1] + (a + 1) % n_in);
        ++a;
      }
    }
  }
  *xy_out = std::move(xy);
}

// Rectangular aperture: a regular grid over the rectangle, two triangles per cell.
void RectangleGrid(const SurfaceModel& model, const MirrorMeshOptions& options, Eigen::MatrixX2d* xy,
                   std::vector<Eigen::Vector3i>* faces) {
  const int nx = std::max(1, static_cast<int>(std::ceil(2 * model.half_x / options.resolution_mm)));
  const int ny = std::max(1, static_cast<int>(std::ceil(2 * model.half_y / options.resolution_mm)));
  if (static_cast<double>(nx + 1) * (ny + 1) > 1e8)
    throw Error("mesh.resolution_mm = " + std::to_string(options.resolution_mm) + ": gives " + std::to_string(nx) +
                " x " + std::to_string(ny) + " cells over the aperture; use a coarser resolution");
  xy->resize((nx + 1) * (ny + 1), 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      xy->row(j * (nx + 1) + i) = model.FromUnit(2.0 * i / nx - 1, 2.0 * j / ny - 1).transpose();
  // Counter-clockwise in (u, v); the map to (x, y) is a rotation and scaling, so also in (x, y).
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      faces->emplace_back(a, b, d);
      faces->emplace_back(a, d, c);
    }
}

}  // namespace

mesh::TriMesh MakeMirrorMesh(const SurfaceModel& model, const MirrorMeshOptions& options) {
  options.Check();
  Eigen::MatrixX2d xy;
  std::vector<Eigen::Vector3i> faces;
  if (model.Round()) DiskGrid(model, options, &xy, &faces);
  else RectangleGrid(model, options, &xy, &faces);
  const int nv = static_cast<int>(xy.rows());
  Eigen::VectorXd h;
  Eigen::MatrixX2d g;
  model.Evaluate(xy, &h, &g);
  mesh::TriMesh out;
  out.V.resize(nv, 3);
  out.N.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    out.V.row(v) << xy(v, 0), xy(v, 1), h[v];
    out.N.row(v) = Eigen::Vector3d(-g(v, 0), -g(v, 1), 1.0).normalized().transpose();
  }
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.F.row(f) = faces[f].transpose();
  if (!options.canonical) {
    const Eigen::Matrix3d R = model.world_from_mirror.linear();
    out.V = (out.V * R.transpose()).rowwise() + model.world_from_mirror.translation().transpose();
    out.N = out.N * R.transpose();
  }
  return out;
}

}  // namespace anamorph::scan
