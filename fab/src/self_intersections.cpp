#include "self_intersections.h"

#include <CGAL/box_intersection_d.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <limits>

namespace anamorph::fab::internal {
namespace {

// The closed bounding box of one face, as CGAL's box intersection wants it.
struct FaceBox {
  using NT = double;
  using ID = std::size_t;
  double lo[3], hi[3];
  std::size_t face;
  static int dimension() { return 3; }
  double min_coord(int d) const { return lo[d]; }
  double max_coord(int d) const { return hi[d]; }
  std::size_t id() const { return face; }
};

// The exact test of CGAL's self_intersections for one candidate pair.
class PairTest {
 public:
  PairTest(const std::vector<Point>& points, const mesh::Faces& F) : p_(points), F_(F) {}

  bool operator()(int f, int g) const {
    const int a[3] = {F_(f, 0), F_(f, 1), F_(f, 2)}, b[3] = {F_(g, 0), F_(g, 1), F_(g, 2)};
    int shared = 0, i0 = -1, j0 = -1, i1 = -1, j1 = -1;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (a[i] != b[j]) continue;
        if (shared == 0) i0 = i, j0 = j; else i1 = i, j1 = j;
        ++shared;
      }
    }
    if (shared >= 2) {
      // A shared edge: they intersect only when folded flat onto each other.
      const Point &u = p_[a[i0]], &v = p_[a[i1]], &r = p_[a[3 - i0 - i1]], &s = p_[b[3 - j0 - j1]];
      return CGAL::coplanar(u, v, r, s) && CGAL::coplanar_orientation(u, v, r, s) == CGAL::POSITIVE;
    }
    const Kernel::Triangle_3 t(p_[a[0]], p_[a[1]], p_[a[2]]), u(p_[b[0]], p_[b[1]], p_[b[2]]);
    if (shared == 1) {
      // A shared vertex: does either triangle meet the other's opposite edge?
      const Kernel::Segment_3 sa(p_[a[(i0 + 1) % 3]], p_[a[(i0 + 2) % 3]]);
      const Kernel::Segment_3 sb(p_[b[(j0 + 1) % 3]], p_[b[(j0 + 2) % 3]]);
      return do_intersect_(t, sb) || do_intersect_(u, sa);
    }
    return do_intersect_(t, u);
  }

 private:
  const std::vector<Point>& p_;
  const mesh::Faces& F_;
  Kernel::Do_intersect_3 do_intersect_;
};

}  // namespace

SelfIntersections FindSelfIntersections(const std::vector<Point>& points, const mesh::Faces& F, bool find_pairs) {
  SelfIntersections out;
  const int nf = static_cast<int>(F.rows());
  constexpr std::size_t kDegenerate = std::numeric_limits<std::size_t>::max();
  std::vector<FaceBox> boxes(nf);
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 4096), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f != range.end(); ++f) {
      const Point &p = points[F(f, 0)], &q = points[F(f, 1)], &r = points[F(f, 2)];
      FaceBox& box = boxes[f];
      // CGAL reports a degenerate face on its own and leaves it out of the pairs.
      box.face = CGAL::collinear(p, q, r) ? kDegenerate : static_cast<std::size_t>(f);
      for (int d = 0; d < 3; ++d) {
        box.lo[d] = std::min({p[d], q[d], r[d]});
        box.hi[d] = std::max({p[d], q[d], r[d]});
      }
    }
  });
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (const FaceBox& box : boxes) {
    if (box.face == kDegenerate) {
      ++out.degenerate_faces;
      continue;
    }
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], box.lo[d]), hi[d] = std::max(hi[d], box.hi[d]);
  }
  const int usable = nf - out.degenerate_faces;
  if (!find_pairs || usable < 2) return out;

  // Slabs across the longest axis, cut at quantiles of (a sample of) the box
  // centres so each holds about as many faces; a few slabs per thread even
  // out the load. A box goes into every slab it overlaps, and a pair is tested
  // only in the slab where the overlap of the two boxes begins, so exactly once.
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
  const int slabs = usable < 20000 ? 1 : 4 * std::max(1, tbb::this_task_arena::max_concurrency());
  std::vector<double> cuts(slabs + 1);
  {
    std::vector<double> centres;
    const int step = std::max(1, nf / 100000);
    for (int f = 0; f < nf; f += step) {
      if (boxes[f].face != kDegenerate) centres.push_back(0.5 * (boxes[f].lo[axis] + boxes[f].hi[axis]));
    }
    for (int s = 1; s < slabs; ++s) {
      const auto at = centres.begin() + static_cast<std::ptrdiff_t>(centres.size() * s / slabs);
      std::nth_element(centres.begin(), at, centres.end());
      cuts[s] = *at;
    }
  }
  cuts[0] = -std::numeric_limits<double>::infinity();
  cuts[slabs] = std::numeric_limits<double>::infinity();
  std::sort(cuts.begin(), cuts.end());

  const PairTest intersect(points, F);
  std::vector<std::size_t> found(slabs, 0);
  tbb::parallel_for(0, slabs, [&](int s) {
    std::vector<FaceBox> part;
    part.reserve(static_cast<std::size_t>(1.2 * usable / slabs) + 16);
    for (const FaceBox& box : boxes) {
      if (box.face != kDegenerate && box.lo[axis] < cuts[s + 1] && box.hi[axis] >= cuts[s]) part.push_back(box);
    }
    std::size_t n = 0;
    auto callback = [&](const FaceBox& x, const FaceBox& y) {
      const double begin = std::max(x.lo[axis], y.lo[axis]);
      if (begin < cuts[s] || begin >= cuts[s + 1]) return;  // another slab tests this pair
      if (intersect(static_cast<int>(x.face), static_cast<int>(y.face))) ++n;
    };
    // Closed boxes: triangles that only touch still count.
    CGAL::box_self_intersection_d<CGAL::Sequential_tag>(part.begin(), part.end(), callback,
                                                        CGAL::Box_intersection_d::Box_traits_d<FaceBox>(), 2000,
                                                        CGAL::Box_intersection_d::CLOSED);
    found[s] = n;
  });
  for (std::size_t n : found) out.pairs += n;
  return out;
}

}  // namespace anamorph::fab::internal
