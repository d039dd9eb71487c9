#pragma once
// Exact nearest-neighbour queries on a fixed set of 3-D points: a k-d tree
// (nanoflann) in double precision.
//
// Used instead of PCL's KdTreeFLANN in the per-point loops: FLANN opens an
// OpenMP parallel region for every single query, and from TBB's worker threads
// each of those costs futex system calls (15 million in one scan pipeline run,
// a quarter of its CPU time).
#include <memory>
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

class PointIndex {
 public:
  // points: N x 3, copied (the index answers with row numbers into it).
  explicit PointIndex(Points points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  const Points& points() const { return points_; }

  // The nearest point to q: false when the index is empty.
  bool Nearest(const Eigen::Vector3d& q, int* index, double* squared_distance) const;
  // The k nearest points to q (fewer if the index holds fewer), closest first.
  void KNearest(const Eigen::Vector3d& q, int k, std::vector<int>* index,
                std::vector<double>* squared_distance = nullptr) const;
  // Every point within `radius` of q, closest first; with max_count > 0 only
  // the max_count closest of them.
  void WithinRadius(const Eigen::Vector3d& q, double radius, std::vector<int>* index, int max_count = 0) const;

 private:
  struct Tree;
  Points points_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace anamorph::scan
