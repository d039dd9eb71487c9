// Filters: crop, statistical outlier removal, voxel grid, RANSAC plane, normals.
#include "anamorph/scan/clean.h"

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <tuple>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/point_index.h"
#include "plane_ransac.h"
#include "threads.h"

namespace anamorph::scan {
namespace {

Eigen::Vector3d Centroid(const PointCloud& cloud) {
  return cloud.size() ? Eigen::Vector3d(cloud.P.colwise().mean().transpose()) : Eigen::Vector3d::Zero();
}

}  // namespace

void CropOptions::Check() const {
  if (box_min.allFinite() != box_max.allFinite()) throw Error("crop.box: give both corners or none");
  if (box_min.allFinite() && (box_min.array() >= box_max.array()).any())
    throw Error("crop.box: min corner must be below the max corner on every axis");
  if (!(radius_mm >= 0)) throw Error("crop.radius_mm = " + std::to_string(radius_mm) + ": must be >= 0");
}

std::vector<int> CropIndices(const PointCloud& cloud, const CropOptions& o) {
  o.Check();
  std::vector<int> keep;
  const bool box = o.box_min.allFinite();
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.P.row(i).transpose();
    if (box && ((p.array() < o.box_min.array()).any() || (p.array() > o.box_max.array()).any())) continue;
    if (o.radius_mm > 0 && (p - o.center).norm() > o.radius_mm) continue;
    keep.push_back(i);
  }
  return keep;
}

void OutlierOptions::Check() const {
  if (neighbors < 2) throw Error("outliers.neighbors = " + std::to_string(neighbors) + ": must be >= 2");
  if (!(stddev > 0)) throw Error("outliers.stddev = " + std::to_string(stddev) + ": must be > 0");
}

// PCL's StatisticalOutlierRemoval, computed the same way (the mean distance
// to the k nearest other points; kept when at most mean + stddev * sigma of
// those means), on PointIndex and in parallel: PCL's runs its queries through
// FLANN one OpenMP region at a time, which took half of the import step.
std::vector<int> StatisticalInliers(const PointCloud& cloud, const OutlierOptions& o) {
  o.Check();
  std::vector<int> kept(static_cast<std::size_t>(cloud.size()));
  std::iota(kept.begin(), kept.end(), 0);
  if (cloud.size() <= o.neighbors) return kept;
  const PointIndex index(cloud.P);
  std::vector<double> mean_gap(static_cast<std::size_t>(cloud.size()));
  tbb::parallel_for(tbb::blocked_range<int>(0, cloud.size(), 4096), [&](const tbb::blocked_range<int>& r) {
    std::vector<int> nb;
    std::vector<double> d2;
    for (int i = r.begin(); i < r.end(); ++i) {
      index.KNearest(cloud.P.row(i).transpose(), o.neighbors + 1, &nb, &d2);  // the first is the point itself
      double sum = 0;
      for (std::size_t k = 1; k < d2.size(); ++k) sum += std::sqrt(d2[k]);
      mean_gap[static_cast<std::size_t>(i)] = sum / o.neighbors;
    }
  });
  double sum = 0, sum2 = 0;
  for (double g : mean_gap) sum += g, sum2 += g * g;
  const double n = static_cast<double>(mean_gap.size());
  const double mean = sum / n, sigma = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1)));
  const double limit = mean + o.stddev * sigma;
  kept.clear();
  for (int i = 0; i < cloud.size(); ++i)
    if (mean_gap[static_cast<std::size_t>(i)] <= limit) kept.push_back(i);
  return kept;
}

// PCL's VoxelGrid, computed the same way (the centroid of the points in each
// voxel of a grid aligned with the axes, in the order of the voxels' linear
// index), in double precision and for any number of voxels (PCL returns the
// input unchanged beyond 2^31 of them).
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_mm) {
  if (!(voxel_mm > 0)) throw Error("voxel_mm = " + std::to_string(voxel_mm) + ": must be > 0");
  const Eigen::Vector3d origin = Centroid(cloud);
  struct Entry {
    std::array<std::int64_t, 3> zyx;  // voxel coordinates, the slowest-varying first
    int point;
  };
  std::vector<Entry> entries(static_cast<std::size_t>(cloud.size()));
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d v = (cloud.P.row(i).transpose() - origin) / voxel_mm;
    entries[static_cast<std::size_t>(i)] = {{static_cast<std::int64_t>(std::floor(v.z())), static_cast<std::int64_t>(std::floor(v.y())),
                                             static_cast<std::int64_t>(std::floor(v.x()))},
                                            i};
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return std::tie(x.zyx, x.point) < std::tie(y.zyx, y.point); });
  std::vector<Eigen::Vector3d> centroids;
  for (std::size_t first = 0; first < entries.size();) {
    std::size_t last = first;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; last < entries.size() && entries[last].zyx == entries[first].zyx; ++last) sum += cloud.P.row(entries[last].point).transpose();
    centroids.push_back(sum / static_cast<double>(last - first));
    first = last;
  }
  PointCloud result;
  result.name = cloud.name;
  result.markers = cloud.markers;
  result.P.resize(static_cast<Eigen::Index>(centroids.size()), 3);
  for (std::size_t i = 0; i < centroids.size(); ++i) result.P.row(static_cast<Eigen::Index>(i)) = centroids[i].transpose();
  return result;
}

bool FindDominantPlane(const PointCloud& cloud, double threshold_mm, Plane* plane, int sample, unsigned seed) {
  if (cloud.size() < 3) return false;
  const Eigen::Vector3d origin = Centroid(cloud);
  PointCloud sub = cloud;
  if (cloud.size() > sample) {
    std::vector<int> idx(cloud.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::mt19937 rng(seed);
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(sample);
    sub = Select(cloud, idx);
  }
  Points centred = sub.P.rowwise() - origin.transpose();
  internal::PlaneFit fit;
  if (!internal::FitPlaneRansac(centred, threshold_mm, 500, true, &fit)) return false;
  const Eigen::Vector3d n(fit.a, fit.b, fit.c);
  // Back to the original frame: n . (p - origin) + d = 0.
  plane->normal = n;
  plane->offset = fit.d - n.dot(origin);
  // Least-squares refit on all inliers of the full cloud.
  std::vector<int> in;
  for (int i = 0; i < cloud.size(); ++i)
    if (std::abs(plane->Distance(cloud.P.row(i).transpose())) < threshold_mm) in.push_back(i);
  if (in.size() >= 3) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : in) c += cloud.P.row(i).transpose();
    c /= static_cast<double>(in.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : in) {
      const Eigen::Vector3d d = cloud.P.row(i).transpose() - c;
      cov += d * d.transpose();
    }
    Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    if (m.dot(n) < 0) m = -m;
    plane->normal = m;
    plane->offset = -m.dot(c);
    in.clear();
    for (int i = 0; i < cloud.size(); ++i)
      if (std::abs(plane->Distance(cloud.P.row(i).transpose())) < threshold_mm) in.push_back(i);
  }
  plane->inliers = std::move(in);
  return true;
}

// PCL's NormalEstimation, computed the same way (the least-variance direction
// of the k nearest points, the point itself among them, turned towards the
// viewpoint), on PointIndex in double precision: PCL's runs each query
// through FLANN in an OpenMP region of its own.
Points EstimateNormals(const PointCloud& cloud, int neighbors, const Eigen::Vector3d& viewpoint, int threads) {
  Points N(cloud.size(), 3);
  if (cloud.size() == 0) return N;
  const PointIndex index(cloud.P);
  tbb::task_arena arena(ResolveThreads(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, cloud.size(), 1024), [&](const tbb::blocked_range<int>& r) {
      std::vector<int> nb;
      for (int i = r.begin(); i < r.end(); ++i) {
        const Eigen::Vector3d p = cloud.P.row(i).transpose();
        index.KNearest(p, neighbors, &nb);
        Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // too few neighbours for a plane
        if (nb.size() >= 3) {
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (int j : nb) mean += cloud.P.row(j).transpose();
          mean /= static_cast<double>(nb.size());
          Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
          for (int j : nb) {
            const Eigen::Vector3d d = cloud.P.row(j).transpose() - mean;
            cov += d * d.transpose();
          }
          const Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
          if (m.allFinite() && m.norm() > 0.5) n = (viewpoint - p).dot(m) < 0 ? Eigen::Vector3d(-m.normalized()) : m.normalized();
        }
        N.row(i) = n.transpose();
      }
    });
  });
  return N;
}

}  // namespace anamorph::scan
