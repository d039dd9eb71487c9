#pragma once
// Built-in optical shapes in their local frame (apex or base at the origin,
// axis +Z), each as analytic patches plus a tessellation with exact normals.
#include <string>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/quadric_patch.h"

namespace anamorph::optics {

enum class ShapeType { kPlane, kDisk, kSphere, kSphericalCap, kParaboloid, kCylinder, kCone };

struct ShapeSpec {
  ShapeType type = ShapeType::kSphere;
  double radius = 100;        // sphere, disk, cylinder, cone base; sphere radius of a spherical cap
  double width = 100;         // plane (x extent)
  double length = 100;        // plane (y extent)
  double height = 100;        // cylinder, cone
  double aperture = 100;      // spherical cap, paraboloid: rim diameter
  double focal_length = 100;  // paraboloid
  bool capped = true;         // cylinder, cone: closed by flat caps
  int resolution = 256;       // segments around the axis when tessellated
  // Throws anamorph::Error naming `where` and the offending field.
  void Check(const std::string& where) const;
  bool IsClosed() const;
};

ShapeType ParseShapeType(const std::string& name, const std::string& where);
const char* ToString(ShapeType type);

// Patches in the shape's local frame (world_from_local = identity).
std::vector<QuadricPatch> ShapePatches(const ShapeSpec& shape);

// A tessellation with exact unit normals; closed shapes are watertight.
mesh::TriMesh TessellateShape(const ShapeSpec& shape);

}  // namespace anamorph::optics
