// The filters written on the project's own k-d tree compute what PCL's do:
// the statistical outlier removal keeps what StatisticalOutlierRemoval keeps,
// the voxel grid gives VoxelGrid's centroids in its order, the normals are
// NormalEstimation's. The dominant plane (PCL's RANSAC) is the true one.
// (PCL's SACSegmentation is not run here: under the sanitizers this program's
// copy of the plane model's destructor, built with other Eigen allocation
// settings, would free what Debian's libpcl_segmentation allocated.)
#include "anamorph/scan/clean.h"

#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/point_index.h"

namespace anamorph::scan {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int i = 0; i < cloud.size(); ++i)
    out->push_back(pcl::PointXYZ(static_cast<float>(cloud.P(i, 0)), static_cast<float>(cloud.P(i, 1)), static_cast<float>(cloud.P(i, 2))));
  return out;
}

// A wavy 300 x 200 mm sheet (up to 20 mm high) centred near the origin, with 0.1 mm noise.
PointCloud WavySheet(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-150, 150), y(-100, 100);
  std::normal_distribution<double> noise(0, 0.1);
  PointCloud cloud;
  cloud.P.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = x(rng), b = y(rng);
    cloud.P.row(i) << a, b, 20 * std::sin(a / 60) * std::cos(b / 45) + noise(rng);
  }
  return cloud;
}

TEST(ScanClean, StatisticalInliersMatchPclAndDropTheOutliers) {
  // A 200 x 200 mm sheet with 0.2 mm noise, then 400 points scattered 10-40 mm off it.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-100, 100), off(10, 40);
  std::normal_distribution<double> noise(0, 0.2);
  const int surface = 20000, outliers = 400;
  PointCloud cloud;
  cloud.P.resize(surface + outliers, 3);
  for (int i = 0; i < surface; ++i) cloud.P.row(i) << u(rng), u(rng), noise(rng);
  for (int i = surface; i < surface + outliers; ++i) cloud.P.row(i) << u(rng), u(rng), (i % 2 ? 1 : -1) * off(rng);

  OutlierOptions o;
  const std::vector<int> ours = StatisticalInliers(cloud, o);
  const long kept_outliers =
      std::count_if(ours.begin(), ours.end(), [&](int i) { return i >= surface; });
  EXPECT_LT(kept_outliers, outliers / 20) << "outliers kept";
  EXPECT_GT(static_cast<double>(ours.size()), 0.97 * surface) << "surface points dropped";

  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(ToPcl(cloud));
  sor.setMeanK(o.neighbors);
  sor.setStddevMulThresh(o.stddev);
  pcl::Indices kept;
  sor.filter(kept);
  std::vector<int> theirs(kept.begin(), kept.end()), differ;
  std::sort(theirs.begin(), theirs.end());
  std::set_symmetric_difference(ours.begin(), ours.end(), theirs.begin(), theirs.end(), std::back_inserter(differ));
  // PCL measures in float: only points on the threshold itself may fall the other way.
  EXPECT_LE(differ.size(), 2u) << ours.size() << " kept here, " << theirs.size() << " by PCL";
}

TEST(ScanClean, VoxelDownsampleIsPclsVoxelGrid) {
  const PointCloud cloud = WavySheet(30000, 8);
  for (const double voxel : {1.7, 4.0, 25.0}) {
    SCOPED_TRACE(::testing::Message() << voxel << " mm voxels");
    const PointCloud ours = VoxelDownsample(cloud, voxel);
    // The grid is aligned with the cloud's centroid (as the scan library always had it with PCL).
    PointCloud centred = cloud;
    const Eigen::Vector3d origin = cloud.P.colwise().mean().transpose();
    centred.P.rowwise() -= origin.transpose();
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(ToPcl(centred));
    grid.setLeafSize(static_cast<float>(voxel), static_cast<float>(voxel), static_cast<float>(voxel));
    pcl::PointCloud<pcl::PointXYZ> theirs;
    grid.filter(theirs);
    // PCL bins in float, this in double: the same voxels but for points
    // within float precision of a face. Each of PCL's centroids is one of
    // ours, and the voxels come in the same order.
    ASSERT_NEAR(static_cast<double>(ours.size()), static_cast<double>(theirs.size()), 0.002 * theirs.size() + 2);
    EXPECT_GT(ours.size(), cloud.size() / 400);
    int matched = 0, in_order = 0;
    const PointIndex index(ours.P);
    int previous = -1;
    for (const auto& p : theirs) {
      int nearest;
      double d2;
      ASSERT_TRUE(index.Nearest(Eigen::Vector3d(p.x, p.y, p.z) + origin, &nearest, &d2));
      if (d2 < 1e-6) ++matched, in_order += nearest > previous, previous = nearest;
    }
    EXPECT_GE(matched, static_cast<int>(0.995 * theirs.size()));
    EXPECT_GE(in_order, matched - 2);
  }
  EXPECT_THROW(VoxelDownsample(cloud, 0.0), Error);
}

TEST(ScanClean, NormalsArePclsNormalEstimationTurnedToTheViewpoint) {
  const PointCloud cloud = WavySheet(20000, 9);
  const Eigen::Vector3d viewpoint(30, -40, 500);
  const int k = 16;
  const Points ours = EstimateNormals(cloud, k, viewpoint, 2);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(ToPcl(cloud));
  ne.setKSearch(k);
  ne.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  pcl::PointCloud<pcl::Normal> theirs;
  ne.compute(theirs);
  ASSERT_EQ(static_cast<int>(theirs.size()), cloud.size());
  int agree = 0;
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d n = ours.row(i).transpose();
    EXPECT_NEAR(n.norm(), 1.0, 1e-9);
    EXPECT_GT(n.dot(viewpoint - cloud.P.row(i).transpose()), 0.0) << i;
    const Eigen::Vector3d t(theirs[i].normal_x, theirs[i].normal_y, theirs[i].normal_z);
    agree += n.dot(t) > std::cos(0.01);  // within 0.6 degrees of PCL's, same side
  }
  // Ties among the k-th neighbours may pick another point: a handful differ a little.
  EXPECT_GE(agree, cloud.size() - cloud.size() / 500);
}

TEST(ScanClean, DominantPlaneIsTheBenchUnderADome) {
  // A tilted bench plane under a dome of the same number of points.
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> u(-200, 200);
  std::normal_distribution<double> noise(0, 0.15);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.05, -0.08, 1).normalized();
  const int each = 8000;
  PointCloud cloud;
  cloud.P.resize(2 * each, 3);
  for (int i = 0; i < each; ++i) {
    const double x = u(rng), y = u(rng);
    cloud.P.row(i) << x, y, 40 - (normal.x() * x + normal.y() * y) / normal.z() + noise(rng);
    const double r2 = (x * x + y * y) / 9;  // at least 74 mm above the bench
    cloud.P.row(each + i) << x / 3, y / 3, 60 + std::sqrt(120 * 120 - r2) + noise(rng);
  }
  Plane ours;
  ASSERT_TRUE(FindDominantPlane(cloud, 0.6, &ours, 100000));
  EXPECT_GT(std::abs(ours.normal.dot(normal)), std::cos(0.002));
  EXPECT_NEAR(std::abs(ours.Distance(Eigen::Vector3d(0, 0, 40))), 0.0, 0.05);
  EXPECT_NEAR(static_cast<double>(ours.inliers.size()), each, 0.002 * each);  // the band is 4 sigma of the noise
}

}  // namespace
}  // namespace anamorph::scan
