#include "anamorph/mesh/transform.h"

namespace anamorph::mesh {

Eigen::Affine3d MakeSimilarity(const Eigen::Vector3d& translation, const Eigen::Vector3d& rotation_xyz_rad,
                               double scale) {
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.translate(translation);
  T.rotate(Eigen::AngleAxisd(rotation_xyz_rad.z(), Eigen::Vector3d::UnitZ()));
  T.rotate(Eigen::AngleAxisd(rotation_xyz_rad.y(), Eigen::Vector3d::UnitY()));
  T.rotate(Eigen::AngleAxisd(rotation_xyz_rad.x(), Eigen::Vector3d::UnitX()));
  T.scale(scale);
  return T;
}

TriMesh Transformed(const TriMesh& mesh, const Eigen::Affine3d& target_from_source) {
  TriMesh out = mesh;
  const Eigen::Matrix3d A = target_from_source.linear();
  const Eigen::Vector3d b = target_from_source.translation();
  out.V = (mesh.V * A.transpose()).rowwise() + b.transpose();
  if (mesh.HasNormals()) {
    const Eigen::Matrix3d normal_matrix = A.inverse().transpose();
    out.N = mesh.N * normal_matrix.transpose();
    out.N.rowwise().normalize();
  }
  if (A.determinant() < 0) out.F.col(1).swap(out.F.col(2));
  return out;
}

}  // namespace anamorph::mesh
