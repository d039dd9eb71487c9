#pragma once
// Cropping and cleaning of one scan (PCL filters and RANSAC).
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan {

struct CropOptions {
  // Axis-aligned box in the scan's own frame; NaN components: no box.
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double radius_mm = 0;  // > 0: keep points within this distance of `center`
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  void Check() const;
};

// Indices of the points kept by the crop.
std::vector<int> CropIndices(const PointCloud& cloud, const CropOptions& options);

struct OutlierOptions {
  int neighbors = 16;      // k of the statistical outlier removal
  double stddev = 2.5;     // keep points whose mean k-NN distance is below mean + stddev * sigma
  void Check() const;
};

// Statistical outlier removal (as PCL's StatisticalOutlierRemoval): indices of the inliers.
std::vector<int> StatisticalInliers(const PointCloud& cloud, const OutlierOptions& options);

// PCL VoxelGrid: centroid of each occupied voxel (normals/intensity dropped,
// markers kept).
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_mm);

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double offset = 0;                                   // normal . p + offset = 0
  std::vector<int> inliers;
  double Distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

// Largest plane by RANSAC (PCL SACSegmentation) on at most `sample` points,
// inliers then collected over the whole cloud. False if fewer than 3 points.
bool FindDominantPlane(const PointCloud& cloud, double threshold_mm, Plane* plane, int sample = 60000,
                       unsigned seed = 1);

// Surface normals by PCL NormalEstimationOMP (k nearest neighbours), oriented
// towards `viewpoint`, on `threads` threads (0: all cores).
Points EstimateNormals(const PointCloud& cloud, int neighbors, const Eigen::Vector3d& viewpoint, int threads = 0);

}  // namespace anamorph::scan
