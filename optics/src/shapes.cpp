#include "anamorph/optics/shapes.h"

#include <cmath>
#include <functional>
#include <map>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"

namespace anamorph::optics {
namespace {

const std::map<std::string, ShapeType>& ShapeNames() {
  static const std::map<std::string, ShapeType> names = {
      {"plane", ShapeType::kPlane},           {"disk", ShapeType::kDisk},
      {"sphere", ShapeType::kSphere},         {"spherical_cap", ShapeType::kSphericalCap},
      {"paraboloid", ShapeType::kParaboloid}, {"cylinder", ShapeType::kCylinder},
      {"cone", ShapeType::kCone}};
  return names;
}

double CapHeight(const ShapeSpec& s) {
  const double a = s.aperture / 2;
  return s.radius - std::sqrt(s.radius * s.radius - a * a);
}

QuadricPatch PlanePatch(double z, double outward_sign, LocalClip clip) {
  QuadricPatch p;  // F = sign * (z - z0)
  p.b = Eigen::Vector3d(0, 0, 0.5 * outward_sign);
  p.c = -outward_sign * z;
  p.clip = clip;
  return p;
}

// Appends a grid of (rows + 1) x segments vertices from point(u in [0,1], phi)
// with normal(point), closing the loop in phi; if `u0_is_pole`, row 0 is one
// vertex. Faces are wound so they face along the normals.
using PointFn = std::function<Eigen::Vector3d(double u, double phi)>;
using NormalFn = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

void AppendGrid(mesh::TriMesh& out, int rows, int segments, bool u0_is_pole, const PointFn& point,
                const NormalFn& normal) {
  const int base = out.NumVertices();
  std::vector<Eigen::Vector3d> P;
  auto add = [&](const Eigen::Vector3d& p) { P.push_back(p); };
  if (u0_is_pole) add(point(0, 0));
  for (int r = u0_is_pole ? 1 : 0; r <= rows; ++r) {
    for (int s = 0; s < segments; ++s) add(point(double(r) / rows, 2 * M_PI * s / segments));
  }
  auto index = [&](int r, int s) {
    if (u0_is_pole) return r == 0 ? base : base + 1 + (r - 1) * segments + (s % segments);
    return base + r * segments + (s % segments);
  };
  std::vector<Eigen::Vector3i> faces;
  for (int r = 0; r < rows; ++r) {
    for (int s = 0; s < segments; ++s) {
      if (u0_is_pole && r == 0) {
        faces.push_back({index(0, 0), index(1, s), index(1, s + 1)});
        continue;
      }
      const int a = index(r, s), b = index(r, s + 1), c = index(r + 1, s), d = index(r + 1, s + 1);
      faces.push_back({a, c, d});
      faces.push_back({a, d, b});
    }
  }
  const int nv = static_cast<int>(P.size());
  out.V.conservativeResize(base + nv, 3);
  out.N.conservativeResize(base + nv, 3);
  for (int i = 0; i < nv; ++i) {
    out.V.row(base + i) = P[i].transpose();
    out.N.row(base + i) = normal(P[i]).transpose();
  }
  // Orient the whole grid by its first face against the analytic normal.
  const Eigen::Vector3d a = out.V.row(faces[0][0]), b = out.V.row(faces[0][1]), c = out.V.row(faces[0][2]);
  const bool flip = (b - a).cross(c - a).dot(out.N.row(faces[0][0]).transpose()) < 0;
  const int f0 = out.NumFaces();
  out.F.conservativeResize(f0 + static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) {
    Eigen::Vector3i f = faces[i];
    if (flip) std::swap(f[1], f[2]);
    out.F.row(f0 + static_cast<int>(i)) = f.transpose();
  }
}

NormalFn PatchNormal(const QuadricPatch& patch) {
  return [patch](const Eigen::Vector3d& p) { return patch.Normal(p); };
}

}  // namespace

ShapeType ParseShapeType(const std::string& name, const std::string& where) {
  const auto it = ShapeNames().find(name);
  if (it != ShapeNames().end()) return it->second;
  std::string known;
  for (const auto& [n, t] : ShapeNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error(where + ".type = \"" + name + "\": unknown shape; use one of " + known);
}

const char* ToString(ShapeType type) {
  for (const auto& [n, t] : ShapeNames()) {
    if (t == type) return n.c_str();
  }
  return "?";
}

void ShapeSpec::Check(const std::string& where) const {
  auto positive = [&](const char* field, double value) {
    if (!(value > 0) || !std::isfinite(value)) {
      throw Error(where + "." + field + " = " + Str(value) + ": must be a finite number > 0");
    }
  };
  switch (type) {
    case ShapeType::kPlane: positive("width", width); positive("length", length); break;
    case ShapeType::kDisk:
    case ShapeType::kSphere: positive("radius", radius); break;
    case ShapeType::kSphericalCap:
      positive("radius", radius);
      positive("aperture", aperture);
      if (aperture > 2 * radius) {
        throw Error(where + ".aperture = " + Str(aperture) + ": must be <= 2 * radius (" +
                    Str(2 * radius) + ") for a spherical cap");
      }
      break;
    case ShapeType::kParaboloid: positive("aperture", aperture); positive("focal_length", focal_length); break;
    case ShapeType::kCylinder:
    case ShapeType::kCone: positive("radius", radius); positive("height", height); break;
  }
  if (resolution < 8 || resolution > 8192) {
    throw Error(where + ".resolution = " + std::to_string(resolution) + ": must be in 8..8192");
  }
}

bool ShapeSpec::IsClosed() const {
  return type == ShapeType::kSphere || ((type == ShapeType::kCylinder || type == ShapeType::kCone) && capped);
}

std::vector<QuadricPatch> ShapePatches(const ShapeSpec& s) {
  std::vector<QuadricPatch> patches;
  QuadricPatch q;
  switch (s.type) {
    case ShapeType::kPlane: {
      LocalClip clip;
      clip.half_x = s.width / 2;
      clip.half_y = s.length / 2;
      patches.push_back(PlanePatch(0, 1, clip));
      break;
    }
    case ShapeType::kDisk: {
      LocalClip clip;
      clip.radial_max = s.radius;
      patches.push_back(PlanePatch(0, 1, clip));
      break;
    }
    case ShapeType::kSphere:
      q.A.setIdentity();
      q.c = -s.radius * s.radius;
      patches.push_back(q);
      break;
    case ShapeType::kSphericalCap:  // apex at the origin, centre at (0, 0, -R)
      q.A.setIdentity();
      q.b = Eigen::Vector3d(0, 0, s.radius);
      q.clip.z_min = -CapHeight(s);
      patches.push_back(q);
      break;
    case ShapeType::kParaboloid:  // z = -(x^2 + y^2) / (4 f), apex at the origin
      q.A.diagonal() << 1, 1, 0;
      q.b = Eigen::Vector3d(0, 0, 2 * s.focal_length);
      q.clip.radial_max = s.aperture / 2;
      patches.push_back(q);
      break;
    case ShapeType::kCylinder:
    case ShapeType::kCone: {
      if (s.type == ShapeType::kCylinder) {
        q.A.diagonal() << 1, 1, 0;
        q.c = -s.radius * s.radius;
      } else {  // x^2 + y^2 = k^2 (h - z)^2, apex at z = h
        const double k2 = (s.radius / s.height) * (s.radius / s.height);
        q.A.diagonal() << 1, 1, -k2;
        q.b = Eigen::Vector3d(0, 0, k2 * s.height);
        q.c = -k2 * s.height * s.height;
      }
      q.clip.z_min = 0;
      q.clip.z_max = s.height;
      patches.push_back(q);
      if (s.capped) {
        LocalClip disk;
        disk.radial_max = s.radius;
        patches.push_back(PlanePatch(0, -1, disk));
        if (s.type == ShapeType::kCylinder) patches.push_back(PlanePatch(s.height, 1, disk));
      }
      break;
    }
  }
  return patches;
}

mesh::TriMesh TessellateShape(const ShapeSpec& s) {
  const int segments = s.resolution;
  const int rows = std::max(2, segments / 4);
  const std::vector<QuadricPatch> patches = ShapePatches(s);
  mesh::TriMesh out;
  out.V.resize(0, 3);
  out.N.resize(0, 3);
  out.F.resize(0, 3);
  switch (s.type) {
    case ShapeType::kPlane: {
      const int n = std::max(2, segments / 8);
      for (int i = 0; i <= n; ++i) {  // a regular grid, two triangles per cell
        for (int j = 0; j <= n; ++j) {
          out.V.conservativeResize(out.NumVertices() + 1, 3);
          out.V.row(out.NumVertices() - 1) << s.width * (double(i) / n - 0.5), s.length * (double(j) / n - 0.5), 0;
        }
      }
      out.N = mesh::Vertices::Zero(out.NumVertices(), 3);
      out.N.col(2).setOnes();
      out.F.resize(2 * n * n, 3);
      int f = 0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const int a = i * (n + 1) + j, b = (i + 1) * (n + 1) + j;
          out.F.row(f++) << a, b, b + 1;
          out.F.row(f++) << a, b + 1, a + 1;
        }
      }
      break;
    }
    case ShapeType::kDisk:
      AppendGrid(out, rows, segments, true,
                 [&](double u, double phi) { return Eigen::Vector3d(s.radius * u * std::cos(phi), s.radius * u * std::sin(phi), 0); },
                 PatchNormal(patches[0]));
      break;
    case ShapeType::kSphere: {
      const int level = std::clamp(static_cast<int>(std::lround(std::log2(segments / 5.0))), 1, 8);
      out = mesh::MakeIcosphere(level, s.radius);
      break;
    }
    case ShapeType::kSphericalCap: {
      const double theta_max = std::asin(std::min(1.0, s.aperture / (2 * s.radius)));
      AppendGrid(out, rows, segments, true,
                 [&](double u, double phi) {
                   const double t = u * theta_max;
                   return Eigen::Vector3d(s.radius * std::sin(t) * std::cos(phi), s.radius * std::sin(t) * std::sin(phi),
                                          s.radius * std::cos(t) - s.radius);
                 },
                 PatchNormal(patches[0]));
      break;
    }
    case ShapeType::kParaboloid: {
      const double a = s.aperture / 2;
      AppendGrid(out, rows, segments, true,
                 [&](double u, double phi) {
                   const double r = u * a;
                   return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), -r * r / (4 * s.focal_length));
                 },
                 PatchNormal(patches[0]));
      break;
    }
    case ShapeType::kCylinder:
    case ShapeType::kCone: {
      const bool cone = s.type == ShapeType::kCone;
      // The cone's apex row collapses to a point: stop one row short of it so no face degenerates.
      const double top = cone ? 1.0 - 1.0 / rows : 1.0;
      AppendGrid(out, rows, segments, false,
                 [&](double u, double phi) {
                   const double z = u * top * s.height;
                   const double r = cone ? s.radius * (1 - z / s.height) : s.radius;
                   return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
                 },
                 PatchNormal(patches[0]));
      if (cone) {  // close the tip with a fan at the apex
        const double z = top * s.height, r = s.radius * (1 - top);
        AppendGrid(out, 1, segments, true,
                   [&](double u, double phi) {
                     return u == 0 ? Eigen::Vector3d(0, 0, s.height)
                                   : Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
                   },
                   [&](const Eigen::Vector3d& p) {
                     return p.head<2>().norm() == 0 ? Eigen::Vector3d(0, 0, 1) : patches[0].Normal(p);
                   });
      }
      if (s.capped) {
        for (size_t i = 1; i < patches.size(); ++i) {
          const double z = i == 1 ? 0.0 : s.height;
          AppendGrid(out, rows / 2, segments, true,
                     [&](double u, double phi) {
                       return Eigen::Vector3d(s.radius * u * std::cos(phi), s.radius * u * std::sin(phi), z);
                     },
                     PatchNormal(patches[i]));
        }
      }
      break;
    }
  }
  return out;
}

}  // namespace anamorph::optics
