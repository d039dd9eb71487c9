#include "plane_ransac.h"

#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include <cmath>

namespace anamorph::scan::internal {

bool FitPlaneRansac(const Points& P, double threshold, int max_iterations, bool refine, PlaneFit* out) {
  if (P.rows() < 3) return false;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    (*cloud)[static_cast<std::size_t>(i)] = pcl::PointXYZ(static_cast<float>(P(i, 0)), static_cast<float>(P(i, 1)), static_cast<float>(P(i, 2)));
  auto model = std::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(cloud);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, threshold);
  ransac.setMaxIterations(max_iterations);
  if (!ransac.computeModel()) return false;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coefficients;
  ransac.getModelCoefficients(coefficients);
  if (refine) {
    Eigen::VectorXf refined;
    model->optimizeModelCoefficients(inliers, coefficients, refined);
    coefficients = refined;
    model->selectWithinDistance(coefficients, threshold, inliers);
  }
  if (coefficients.size() != 4 || inliers.size() < 3) return false;
  const double len = Eigen::Vector3d(coefficients[0], coefficients[1], coefficients[2]).norm();
  if (!(len > 0) || !std::isfinite(len)) return false;
  out->a = coefficients[0] / len;
  out->b = coefficients[1] / len;
  out->c = coefficients[2] / len;
  out->d = coefficients[3] / len;
  out->inliers.assign(inliers.begin(), inliers.end());
  return true;
}

}  // namespace anamorph::scan::internal
