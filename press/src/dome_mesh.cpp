#include "anamorph/press/dome_mesh.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "anamorph/mesh/error.h"
#include "anamorph/press/bulge_model.h"

namespace anamorph::press {

void DomeMeshOptions::Check() const {
  if (rings < 1 || rings > 4096) throw Error("dome.rings = " + std::to_string(rings) + ": must be in 1..4096");
  if (segments < 3 || segments > 16384) throw Error("dome.segments = " + std::to_string(segments) + ": must be in 3..16384");
}

mesh::TriMesh MakeDomeMesh(double a, double h, const DomeMeshOptions& o) {
  o.Check();
  if (!(a > 0.0)) throw Error("dome: die radius = " + std::to_string(a) + " mm: must be > 0");
  if (!(h > 0.0) || h >= a) throw Error("dome: height = " + std::to_string(h) + " mm: must be in (0, die radius)");
  const double R = DomeRadius(a, h);
  const double theta_max = std::asin(a / R);  // h < a: cap smaller than a hemisphere
  mesh::TriMesh m;
  const int nv = 1 + o.rings * o.segments;
  m.V.resize(nv, 3);
  m.N.resize(nv, 3);
  m.V.row(0) << 0.0, 0.0, h;
  m.N.row(0) << 0.0, 0.0, 1.0;
  for (int r = 1; r <= o.rings; ++r) {
    const double theta = theta_max * r / o.rings;  // equal arc length rings
    for (int s = 0; s < o.segments; ++s) {
      const double phi = 2.0 * std::numbers::pi * s / o.segments;
      const double nx = std::sin(theta) * std::cos(phi), ny = std::sin(theta) * std::sin(phi), nz = std::cos(theta);
      const int i = 1 + (r - 1) * o.segments + s;
      m.V.row(i) << R * nx, R * ny, h - R + R * nz;
      m.N.row(i) << nx, ny, nz;
    }
  }
  m.V.row(0).z() = h;
  // The rim ring lies exactly on z = 0.
  for (int s = 0; s < o.segments; ++s) m.V(1 + (o.rings - 1) * o.segments + s, 2) = 0.0;
  const int nf = o.segments + 2 * o.segments * (o.rings - 1);
  m.F.resize(nf, 3);
  int f = 0;
  for (int s = 0; s < o.segments; ++s) m.F.row(f++) << 0, 1 + s, 1 + (s + 1) % o.segments;
  for (int r = 1; r < o.rings; ++r) {
    const int in = 1 + (r - 1) * o.segments, out = 1 + r * o.segments;
    for (int s = 0; s < o.segments; ++s) {
      const int s1 = (s + 1) % o.segments;
      m.F.row(f++) << in + s, out + s, out + s1;
      m.F.row(f++) << in + s, out + s1, in + s1;
    }
  }
  return m;
}

}  // namespace anamorph::press
