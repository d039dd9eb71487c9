#include "anamorph/scan/point_cloud.h"

#include <algorithm>

namespace anamorph::scan {

PointCloud Select(const PointCloud& cloud, const std::vector<int>& keep) {
  PointCloud out;
  out.name = cloud.name;
  out.markers = cloud.markers;
  const int n = static_cast<int>(keep.size());
  out.P.resize(n, 3);
  if (cloud.HasNormals()) out.N.resize(n, 3);
  if (cloud.HasIntensity()) out.intensity.resize(n);
  for (int i = 0; i < n; ++i) {
    out.P.row(i) = cloud.P.row(keep[i]);
    if (cloud.HasNormals()) out.N.row(i) = cloud.N.row(keep[i]);
    if (cloud.HasIntensity()) out.intensity[i] = cloud.intensity[keep[i]];
  }
  return out;
}

PointCloud Transformed(const PointCloud& cloud, const Eigen::Isometry3d& target_from_source) {
  PointCloud out = cloud;
  const Eigen::Matrix3d R = target_from_source.linear();
  const Eigen::Vector3d t = target_from_source.translation();
  out.P = (cloud.P * R.transpose()).rowwise() + t.transpose();
  if (cloud.HasNormals()) out.N = cloud.N * R.transpose();
  for (auto& m : out.markers) m.p = target_from_source * m.p;
  return out;
}

PointCloud Merge(const std::vector<PointCloud>& parts) {
  PointCloud out;
  Eigen::Index total = 0;
  bool normals = !parts.empty(), intensity = !parts.empty();
  for (const auto& p : parts) {
    total += p.P.rows();
    normals = normals && p.HasNormals();
    intensity = intensity && p.HasIntensity();
  }
  out.P.resize(total, 3);
  if (normals) out.N.resize(total, 3);
  if (intensity) out.intensity.resize(total);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    for (const auto& m : p.markers)
      if (std::none_of(out.markers.begin(), out.markers.end(), [&](const Marker& o) { return o.id == m.id; }))
        out.markers.push_back(m);
    out.P.middleRows(at, p.P.rows()) = p.P;
    if (normals) out.N.middleRows(at, p.P.rows()) = p.N;
    if (intensity) out.intensity.segment(at, p.P.rows()) = p.intensity;
    at += p.P.rows();
  }
  if (!parts.empty()) out.name = parts.front().name;
  return out;
}

}  // namespace anamorph::scan
