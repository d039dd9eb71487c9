#include "anamorph/fab/alpha_wrap.h"

#include <CGAL/alpha_wrap_3.h>

#include <array>

#include "anamorph/mesh/error.h"
#include "cgal_mesh.h"

namespace anamorph::fab {

void AlphaWrapOptions::Check() const {
  if (!(alpha_mm > 0.0)) throw Error("alpha_wrap.alpha_mm = " + Str(alpha_mm) + ": must be > 0");
  if (!(offset_mm > 0.0)) throw Error("alpha_wrap.offset_mm = " + Str(offset_mm) + ": must be > 0");
}

mesh::TriMesh AlphaWrap(const mesh::TriMesh& soup, const AlphaWrapOptions& options) {
  options.Check();
  std::vector<internal::Point> points;
  points.reserve(soup.NumVertices());
  for (int v = 0; v < soup.NumVertices(); ++v) points.emplace_back(soup.V(v, 0), soup.V(v, 1), soup.V(v, 2));
  std::vector<std::array<std::size_t, 3>> faces;
  faces.reserve(soup.NumFaces());
  for (int f = 0; f < soup.NumFaces(); ++f) {
    faces.push_back({static_cast<std::size_t>(soup.F(f, 0)), static_cast<std::size_t>(soup.F(f, 1)),
                     static_cast<std::size_t>(soup.F(f, 2))});
  }
  internal::SurfaceMesh wrap;
  CGAL::alpha_wrap_3(points, faces, options.alpha_mm, options.offset_mm, wrap);
  if (wrap.number_of_faces() == 0) throw Error("alpha wrap produced an empty mesh; is the input empty?");
  return internal::FromSurfaceMesh(wrap);
}

}  // namespace anamorph::fab
