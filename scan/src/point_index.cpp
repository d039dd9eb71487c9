#include "anamorph/scan/point_index.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>

namespace anamorph::scan {

struct PointIndex::Tree {
  using Id = std::uint32_t;  // nanoflann's default index type
  // nanoflann's view of the rows of a Points matrix.
  struct Rows {
    const Points* points;
    std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(points->rows()); }
    double kdtree_get_pt(std::size_t i, std::size_t dim) const {
      return (*points)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(dim));
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
  };
  using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Rows, double, Id>, Rows, 3, Id>;

  Rows rows;
  KdTree tree;
  explicit Tree(const Points* p) : rows{p}, tree(3, rows, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    tree.buildIndex();
  }
};

PointIndex::PointIndex(Points points) : points_(std::move(points)), tree_(std::make_unique<Tree>(&points_)) {}

PointIndex::~PointIndex() = default;

bool PointIndex::Nearest(const Eigen::Vector3d& q, int* index, double* squared_distance) const {
  if (points_.rows() == 0) return false;
  Tree::Id i = 0;
  double d2 = 0;
  nanoflann::KNNResultSet<double, Tree::Id> result(1);
  result.init(&i, &d2);
  tree_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  *index = static_cast<int>(i);
  *squared_distance = d2;
  return true;
}

void PointIndex::KNearest(const Eigen::Vector3d& q, int k, std::vector<int>* index,
                          std::vector<double>* squared_distance) const {
  const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)),
                                                 static_cast<std::size_t>(points_.rows()));
  std::vector<Tree::Id> found(want);
  std::vector<double> d2(want);
  const std::size_t got = want ? tree_->tree.knnSearch(q.data(), want, found.data(), d2.data()) : 0;
  index->assign(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(got));
  if (squared_distance) squared_distance->assign(d2.begin(), d2.begin() + static_cast<std::ptrdiff_t>(got));
}

void PointIndex::WithinRadius(const Eigen::Vector3d& q, double radius, std::vector<int>* index, int max_count) const {
  index->clear();
  const double r2 = radius * radius;
  if (max_count > 0) {  // the max_count nearest, then those inside the radius
    std::vector<double> d2;
    KNearest(q, max_count, index, &d2);
    const auto inside = std::find_if(d2.begin(), d2.end(), [&](double d) { return d > r2; }) - d2.begin();
    index->resize(static_cast<std::size_t>(inside));
    return;
  }
  std::vector<std::pair<Tree::Id, double>> hits;
  tree_->tree.radiusSearch(q.data(), r2, hits, nanoflann::SearchParams(32, 0, true));  // squared radius
  index->reserve(hits.size());
  for (const auto& h : hits) index->push_back(static_cast<int>(h.first));
}

}  // namespace anamorph::scan
