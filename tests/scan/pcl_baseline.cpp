#include "pcl_baseline.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/surface/gp3.h>
#include <pcl/surface/mls.h>

#include "anamorph/mesh/vertex_normals.h"

namespace anamorph::scan::testing {

mesh::TriMesh PclBaselineMesh(const Points& points, double voxel_mm, double mls_radius_mm) {
  const Eigen::Vector3d origin = points.colwise().mean().transpose();
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d p = points.row(i).transpose() - origin;
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  auto down = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(voxel_mm, voxel_mm, voxel_mm);
  grid.filter(*down);
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
  mls.setInputCloud(down);
  mls.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  mls.setSearchRadius(mls_radius_mm);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(2);
  auto smooth = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  mls.process(*smooth);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  gp3.setSearchRadius(4 * voxel_mm);
  gp3.setMu(2.5);
  gp3.setMaximumNearestNeighbors(60);
  gp3.setMaximumSurfaceAngle(M_PI / 4);
  gp3.setMinimumAngle(M_PI / 18);
  gp3.setMaximumAngle(2 * M_PI / 3);
  gp3.setNormalConsistency(false);
  gp3.setInputCloud(smooth);
  gp3.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
  pcl::PolygonMesh pm;
  gp3.reconstruct(pm);
  mesh::TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(smooth->size()), 3);
  for (std::size_t i = 0; i < smooth->size(); ++i)
    m.V.row(i) << (*smooth)[i].x + origin.x(), (*smooth)[i].y + origin.y(), (*smooth)[i].z + origin.z();
  m.F.resize(static_cast<Eigen::Index>(pm.polygons.size()), 3);
  for (std::size_t f = 0; f < pm.polygons.size(); ++f)
    m.F.row(f) << pm.polygons[f].vertices[0], pm.polygons[f].vertices[1], pm.polygons[f].vertices[2];
  m.N = mesh::VertexNormals(m.V, m.F);
  return m;
}

}  // namespace anamorph::scan::testing
