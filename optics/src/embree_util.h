#pragma once
// Private Embree helpers shared by the optics scenes (not a public header).
#include <embree3/rtcore.h>

#include <limits>
#include <string>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/ray.h"

namespace anamorph::optics::embree {

// Extra rtcNewDevice configuration, appended to "verbose=0": e.g.
// ANAMORPH_EMBREE_CONFIG=isa=sse4.2 or isa=avx2 runs the optics on that
// instruction set (Embree picks the best the CPU has otherwise).
inline constexpr const char* kDeviceConfigVariable = "ANAMORPH_EMBREE_CONFIG";
std::string DeviceConfig();

// One process-wide device; Embree builds use TBB's threads.
RTCDevice Device();

// Adds `mesh` as a triangle geometry (float copy of the vertices) to `scene`
// and returns its geometry id.
unsigned AttachTriangles(RTCScene scene, const mesh::TriMesh& mesh);

// Debian's Embree has ray masks compiled in: a zero mask misses everything,
// so every field is set here.
inline RTCRayHit MakeRayHit(const Ray& ray, double t_min, double t_max) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(ray.origin.x());
  rh.ray.org_y = static_cast<float>(ray.origin.y());
  rh.ray.org_z = static_cast<float>(ray.origin.z());
  rh.ray.dir_x = static_cast<float>(ray.direction.x());
  rh.ray.dir_y = static_cast<float>(ray.direction.y());
  rh.ray.dir_z = static_cast<float>(ray.direction.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = t_max >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity()
                                                           : static_cast<float>(t_max);
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Double-precision ray/triangle distance (Moller-Trumbore) for refining a
// float hit; returns false when the ray is parallel to the triangle.
bool RefineTriangleHit(const mesh::TriMesh& mesh, int face, const Ray& ray, double& t, double& u, double& v);

}  // namespace anamorph::optics::embree
