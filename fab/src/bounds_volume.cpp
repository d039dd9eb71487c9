#include "bounds_volume.h"

#include <CGAL/Projection_traits_xy_3.h>

#include <algorithm>
#include <limits>

namespace anamorph::fab::internal {
namespace {

using Traits2 = CGAL::Projection_traits_xy_3<Kernel>;

// Is the shell outward oriented? CGAL's local test at its highest vertex v:
// along the steepest edge down from v, the upper of its two faces must wind
// counter-clockwise seen from above. `ring` holds the faces around v.
bool OutwardAt(int v, const std::vector<int>& ring, const std::vector<Point>& points, const mesh::Faces& F) {
  auto corner = [&](int f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) == v) return k;
    return 0;
  };
  const Kernel::Compare_slope_3 compare_slope;
  int best = ring.front();  // the face holding the incoming edge s -> v of least slope
  for (int f : ring) {
    const int s = F(f, (corner(f) + 2) % 3), t = F(best, (corner(best) + 2) % 3);
    if (compare_slope(points[s], points[v], points[t], points[v]) == CGAL::SMALLER) best = f;
  }
  const int s = F(best, (corner(best) + 2) % 3);
  int opposite = -1;  // the face on the other side, holding v -> s
  for (int f : ring)
    if (F(f, (corner(f) + 1) % 3) == s) opposite = f;
  if (opposite < 0) return false;  // an open fan: excluded by the caller
  const Point& p1 = points[s];
  const Point& p2 = points[v];
  const Point& p3 = points[F(best, (corner(best) + 1) % 3)];
  const Point& p4 = points[F(opposite, (corner(opposite) + 2) % 3)];
  const Traits2::Orientation_2 orientation_2 = Traits2().orientation_2_object();
  const CGAL::Orientation o123 = orientation_2(p1, p2, p3), o214 = orientation_2(p2, p1, p4);
  if (o123 == CGAL::COLLINEAR) return o214 == CGAL::LEFT_TURN;
  if (o214 == CGAL::COLLINEAR) return o123 == CGAL::LEFT_TURN;
  if (o123 == o214) return o123 == CGAL::LEFT_TURN;
  if (o123 == CGAL::LEFT_TURN) return CGAL::orientation(p1, p2, p3, p4) == CGAL::NEGATIVE;
  return CGAL::orientation(p2, p1, p4, p3) == CGAL::NEGATIVE;
}

// The sign of the xy orientation of (a, b, p) with p moved by (e, e^2) for an
// infinitesimal e, so that p is never on a line through a and b (unless a
// and b coincide in xy: 0).
int PerturbedSide(const Point& a, const Point& b, const Point& p) {
  const CGAL::Orientation o = Traits2().orientation_2_object()(a, b, p);
  if (o != CGAL::COLLINEAR) return o == CGAL::LEFT_TURN ? 1 : -1;
  if (a.y() != b.y()) return a.y() > b.y() ? 1 : -1;
  if (a.x() != b.x()) return b.x() > a.x() ? 1 : -1;
  return 0;
}

// Does the upward vertical ray from (perturbed) p cross the triangle? 0 no,
// 1 yes, -1 when p lies on it (impossible without self-intersections).
int Crosses(const Point& a, const Point& b, const Point& c, const Point& p) {
  const int s = PerturbedSide(a, b, p);
  if (s == 0 || PerturbedSide(b, c, p) != s || PerturbedSide(c, a, p) != s) return 0;
  const CGAL::Orientation side = CGAL::orientation(a, b, c, p);
  if (side == CGAL::COPLANAR) return -1;
  // Counter-clockwise from above (s > 0) means the normal points up: p is
  // below the triangle when it is on the negative side.
  return (side == CGAL::NEGATIVE) == (s > 0) ? 1 : 0;
}

}  // namespace

bool BoundsVolume(const std::vector<Point>& points, const mesh::Faces& F, const mesh::EdgeTopology& topology) {
  const int nc = topology.components, nf = static_cast<int>(F.rows());
  if (nc <= 1) return true;
  // Faces by shell.
  std::vector<int> start(nc + 1, 0), faces(nf);
  for (int f = 0; f < nf; ++f) ++start[topology.face_component[f] + 1];
  for (int c = 0; c < nc; ++c) start[c + 1] += start[c];
  {
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int f = 0; f < nf; ++f) faces[next[topology.face_component[f]]++] = f;
  }
  // Each shell's highest vertex (the first in index order, as CGAL picks it),
  // its orientation and its bounding box.
  std::vector<int> top(nc, -1);
  std::vector<CGAL::Bbox_3> box(nc);
  for (int c = 0; c < nc; ++c) {
    for (int i = start[c]; i < start[c + 1]; ++i) {
      for (int k = 0; k < 3; ++k) {
        const int v = F(faces[i], k);
        box[c] += points[v].bbox();
        if (top[c] < 0 || points[v].z() > points[top[c]].z() || (points[v].z() == points[top[c]].z() && v < top[c])) {
          top[c] = v;
        }
      }
    }
  }
  std::vector<char> outward(nc);
  for (int c = 0; c < nc; ++c) {
    std::vector<int> ring;
    for (int i = start[c]; i < start[c + 1]; ++i)
      if (F(faces[i], 0) == top[c] || F(faces[i], 1) == top[c] || F(faces[i], 2) == top[c]) ring.push_back(faces[i]);
    outward[c] = OutwardAt(top[c], ring, points, F);
  }
  // Nesting depth of each shell: how many others hold its highest vertex
  // inside (ray parity; shells do not intersect, so any vertex tells).
  std::vector<int> depth(nc, 0);
  for (int c = 0; c < nc; ++c) {
    struct Query {
      double x;
      int shell;
    };
    std::vector<Query> queries;
    for (int d = 0; d < nc; ++d) {
      const Point& p = points[top[d]];
      if (d != c && p.x() >= box[c].xmin() && p.x() <= box[c].xmax() && p.y() >= box[c].ymin() &&
          p.y() <= box[c].ymax() && p.z() <= box[c].zmax()) {
        queries.push_back({p.x(), d});
      }
    }
    if (queries.empty()) continue;
    std::sort(queries.begin(), queries.end(), [](const Query& l, const Query& r) { return l.x < r.x; });
    std::vector<char> parity(queries.size(), 0);
    for (int i = start[c]; i < start[c + 1]; ++i) {
      const Point &a = points[F(faces[i], 0)], &b = points[F(faces[i], 1)], &e = points[F(faces[i], 2)];
      const double x0 = std::min({a.x(), b.x(), e.x()}), x1 = std::max({a.x(), b.x(), e.x()});
      const double y0 = std::min({a.y(), b.y(), e.y()}), y1 = std::max({a.y(), b.y(), e.y()});
      auto q = std::lower_bound(queries.begin(), queries.end(), x0,
                                [](const Query& query, double x) { return query.x < x; });
      for (; q != queries.end() && q->x <= x1; ++q) {
        const Point& p = points[top[q->shell]];
        if (p.y() < y0 || p.y() > y1) continue;
        const int crossing = Crosses(a, b, e, p);
        if (crossing < 0) return false;
        parity[q - queries.begin()] ^= static_cast<char>(crossing);
      }
    }
    for (std::size_t q = 0; q < queries.size(); ++q) depth[queries[q].shell] += parity[q];
  }
  // CGAL's rule: the outermost shells are all oriented alike, and each level
  // of nesting flips the orientation.
  int reference = -1;
  for (int c = 0; c < nc; ++c)
    if (depth[c] == 0) reference = c;
  if (reference < 0) return false;
  for (int c = 0; c < nc; ++c) {
    if (static_cast<bool>(outward[c]) != (static_cast<bool>(outward[reference]) != (depth[c] % 2 == 1))) return false;
  }
  return true;
}

}  // namespace anamorph::fab::internal
