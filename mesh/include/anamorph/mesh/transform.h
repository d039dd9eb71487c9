#pragma once
// Rigid and similarity transforms of meshes. A transform is an Eigen affine
// map; normals go through the inverse transpose of its linear part.
#include <Eigen/Geometry>

#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::mesh {

// world_from_local = T(translation) * Rz * Ry * Rx * S(scale); rotations in radians.
Eigen::Affine3d MakeSimilarity(const Eigen::Vector3d& translation, const Eigen::Vector3d& rotation_xyz_rad,
                               double scale = 1.0);

// Returns the mesh mapped by `target_from_source`. A transform with negative
// determinant also flips the faces' winding so they stay outward.
TriMesh Transformed(const TriMesh& mesh, const Eigen::Affine3d& target_from_source);

}  // namespace anamorph::mesh
