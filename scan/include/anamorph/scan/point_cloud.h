#pragma once
// A scanned point cloud: positions (mm) with optional normals and intensity,
// and the reference markers the scanner located in the same frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace anamorph::scan {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #P x 3, mm

// A reference marker (sticker) located by the scanner: its id, the same in
// every scan that sees it, and its centre in the scan's frame (mm).
struct Marker {
  std::string id;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct PointCloud {
  Points P;                   // positions, mm
  Points N;                   // optional unit normals: empty or #P x 3
  Eigen::VectorXd intensity;  // optional: empty or #P
  std::string name;           // where it came from (file name), for messages
  std::vector<Marker> markers;  // optional; kept by Select, moved by Transformed

  int size() const { return static_cast<int>(P.rows()); }
  bool HasNormals() const { return N.rows() == P.rows() && P.rows() > 0; }
  bool HasIntensity() const { return intensity.size() == P.rows() && P.rows() > 0; }
};

// Rows of `cloud` listed in `keep` (normals and intensity follow; markers are kept).
PointCloud Select(const PointCloud& cloud, const std::vector<int>& keep);

// The cloud mapped by `target_from_source` (normals rotated, markers moved).
PointCloud Transformed(const PointCloud& cloud, const Eigen::Isometry3d& target_from_source);

// Concatenation; normals/intensity are kept only if every part has them;
// markers of all parts, the first part's position for a repeated id.
PointCloud Merge(const std::vector<PointCloud>& parts);

}  // namespace anamorph::scan
