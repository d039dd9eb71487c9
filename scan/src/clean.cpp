// Filters: crop, statistical outlier removal, voxel grid, RANSAC plane, normals.
#include "anamorph/scan/clean.h"

#include <Eigen/Eigenvalues>
#include <pcl/ModelCoefficients.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/point_index.h"
#include "threads.h"

namespace anamorph::scan {
namespace {

// PCL works in float: keep coordinates near the origin.
pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud, const Eigen::Vector3d& origin) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(static_cast<std::size_t>(cloud.size()));
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.P.row(i).transpose() - origin;
    (*out)[i] = pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  return out;
}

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

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_mm) {
  if (!(voxel_mm > 0)) throw Error("voxel_mm = " + std::to_string(voxel_mm) + ": must be > 0");
  const Eigen::Vector3d origin = Centroid(cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(ToPcl(cloud, origin));
  const float leaf = static_cast<float>(voxel_mm);
  grid.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<pcl::PointXYZ> out;
  grid.filter(out);
  PointCloud result;
  result.name = cloud.name;
  result.markers = cloud.markers;
  result.P.resize(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    result.P.row(i) = Eigen::Vector3d(out[i].x, out[i].y, out[i].z).transpose() + origin.transpose();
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
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold_mm);
  seg.setMaxIterations(500);
  seg.setOptimizeCoefficients(true);
  seg.setInputCloud(ToPcl(sub, origin));
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  if (coeff.values.size() != 4 || inliers.indices.size() < 3) return false;
  Eigen::Vector3d n(coeff.values[0], coeff.values[1], coeff.values[2]);
  const double len = n.norm();
  if (!(len > 0)) return false;
  n /= len;
  // Back to the original frame: n . (p - origin) + d = 0.
  plane->normal = n;
  plane->offset = coeff.values[3] / len - n.dot(origin);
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

Points EstimateNormals(const PointCloud& cloud, int neighbors, const Eigen::Vector3d& viewpoint, int threads) {
  const Eigen::Vector3d origin = Centroid(cloud);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(static_cast<unsigned>(ResolveThreads(threads)));
  ne.setInputCloud(ToPcl(cloud, origin));
  ne.setKSearch(neighbors);
  const Eigen::Vector3d vp = viewpoint - origin;
  ne.setViewPoint(static_cast<float>(vp.x()), static_cast<float>(vp.y()), static_cast<float>(vp.z()));
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  Points N(cloud.size(), 3);
  for (int i = 0; i < cloud.size(); ++i) {
    Eigen::Vector3d n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    if (!n.allFinite() || n.norm() < 0.5) n = Eigen::Vector3d::UnitZ();
    N.row(i) = n.normalized().transpose();
  }
  return N;
}

}  // namespace anamorph::scan
