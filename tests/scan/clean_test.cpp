// The statistical outlier removal keeps what PCL's StatisticalOutlierRemoval
// keeps, and drops the scattered outliers.
#include "anamorph/scan/clean.h"

#include <gtest/gtest.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <iterator>
#include <random>

namespace anamorph::scan {
namespace {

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

  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int i = 0; i < cloud.size(); ++i)
    pcl_cloud->push_back(pcl::PointXYZ(static_cast<float>(cloud.P(i, 0)), static_cast<float>(cloud.P(i, 1)),
                                       static_cast<float>(cloud.P(i, 2))));
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(pcl_cloud);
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

}  // namespace
}  // namespace anamorph::scan
