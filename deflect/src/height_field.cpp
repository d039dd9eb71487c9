#include "anamorph/deflect/height_field.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/vertex_normals.h"

namespace anamorph::deflect {

HeightField::HeightField(const mesh::TriMesh& mesh) : mesh_(mesh) {
  if (mesh_.NumFaces() == 0) throw Error("mirror mesh: no triangles");
  if (!mesh_.HasNormals()) mesh_.N = mesh::VertexNormals(mesh_.V, mesh_.F);
  lo_ = mesh_.V.leftCols<2>().colwise().minCoeff().transpose();
  hi_ = mesh_.V.leftCols<2>().colwise().maxCoeff().transpose();
  min_z_ = mesh_.V.col(2).minCoeff();
  max_z_ = mesh_.V.col(2).maxCoeff();
  double edges = 0;
  for (int f = 0; f < mesh_.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)), c = mesh_.V.row(mesh_.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.z() > 1e-9 * n.norm())) {
      throw Error("mirror mesh: face " + std::to_string(f) + " has normal z = " + Str(n.normalized().z()) +
                  ": the mirror must be a height field z = h(x, y) with its reflective side up (+Z) and faces wound "
                  "counter-clockwise seen from above; move it into its fixture frame first");
    }
    edges += (b - a).head<2>().norm();
  }
  step_ = std::max(0.05, 0.5 * edges / mesh_.NumFaces());
  cell_ = 2 * step_;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi_.x() - lo_.x()) / cell_)) + 1);
  ny_ = std::max(1, static_cast<int>(std::ceil((hi_.y() - lo_.y()) / cell_)) + 1);
  buckets_.assign(static_cast<size_t>(nx_) * ny_, {});
  for (int f = 0; f < mesh_.NumFaces(); ++f) {
    Eigen::Vector2d a = mesh_.V.row(mesh_.F(f, 0)).head<2>(), lo = a, hi = a;
    for (int k = 1; k < 3; ++k) {
      const Eigen::Vector2d p = mesh_.V.row(mesh_.F(f, k)).head<2>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const int i0 = static_cast<int>((lo.x() - lo_.x()) / cell_), i1 = static_cast<int>((hi.x() - lo_.x()) / cell_);
    const int j0 = static_cast<int>((lo.y() - lo_.y()) / cell_), j1 = static_cast<int>((hi.y() - lo_.y()) / cell_);
    for (int j = j0; j <= std::min(j1, ny_ - 1); ++j)
      for (int i = i0; i <= std::min(i1, nx_ - 1); ++i) buckets_[static_cast<size_t>(j) * nx_ + i].push_back(f);
  }
}

std::optional<SurfacePoint> HeightField::At(double x, double y) const {
  if (x < lo_.x() || y < lo_.y() || x > hi_.x() || y > hi_.y()) return std::nullopt;
  const int i = std::min(nx_ - 1, static_cast<int>((x - lo_.x()) / cell_));
  const int j = std::min(ny_ - 1, static_cast<int>((y - lo_.y()) / cell_));
  for (int f : buckets_[static_cast<size_t>(j) * nx_ + i]) {
    const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)), c = mesh_.V.row(mesh_.F(f, 2));
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    const double l1 = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double l2 = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    const double l0 = 1 - l1 - l2;
    constexpr double kTol = -1e-12;
    if (l0 < kTol || l1 < kTol || l2 < kTol) continue;
    SurfacePoint p;
    p.face = f;
    p.barycentric = Eigen::Vector3d(l0, l1, l2);
    p.z = l0 * a.z() + l1 * b.z() + l2 * c.z();
    p.normal = (l0 * mesh_.N.row(mesh_.F(f, 0)) + l1 * mesh_.N.row(mesh_.F(f, 1)) + l2 * mesh_.N.row(mesh_.F(f, 2)))
                   .transpose()
                   .normalized();
    return p;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector3d> HeightField::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                      const std::function<double(double, double)>* offset) const {
  if (std::abs(direction.z()) < 1e-9) return std::nullopt;
  // Height above the surface along the ray; nullopt outside the mesh.
  auto above = [&](double t) -> std::optional<double> {
    const Eigen::Vector3d p = origin + t * direction;
    const auto s = At(p.x(), p.y());
    if (!s) return std::nullopt;
    return p.z() - s->z - (offset ? (*offset)(p.x(), p.y()) : 0.0);
  };
  const double margin = 1.0 + (max_z_ - min_z_) * 0.05;
  double t0 = ((max_z_ + margin) - origin.z()) / direction.z();
  const double t1 = ((min_z_ - margin) - origin.z()) / direction.z();
  if (t1 < 0 && t0 < 0) return std::nullopt;
  t0 = std::max(t0, 0.0);
  if (t1 <= t0) return std::nullopt;
  const double xy_speed = std::max(1e-9, direction.head<2>().norm());
  const double dt = std::min((t1 - t0) / 4, step_ / xy_speed);
  bool have_prev = false;
  double prev_t = t0, prev_value = 0;
  for (double t = t0; t <= t1 + dt; t += dt) {
    const auto value = above(t);
    if (value && have_prev && prev_value > 0 && *value <= 0) {
      // Bracketed: regula falsi (Illinois), exact on one planar triangle.
      double a = prev_t, b = t, fa = prev_value, fb = *value;
      int side = 0;
      for (int it = 0; it < 100 && std::abs(b - a) > 1e-12; ++it) {
        const double m = b - fb * (b - a) / (fb - fa);
        const auto fm = above(m);
        if (!fm) break;
        if (std::abs(*fm) < 1e-12) return origin + m * direction;
        if ((*fm > 0) == (fa > 0)) {
          a = m, fa = *fm;
          if (side == -1) fb /= 2;
          side = -1;
        } else {
          b = m, fb = *fm;
          if (side == 1) fa /= 2;
          side = 1;
        }
      }
      return origin + 0.5 * (a + b) * direction;
    }
    have_prev = value.has_value();
    if (value) prev_value = *value, prev_t = t;
  }
  return std::nullopt;
}

}  // namespace anamorph::deflect
