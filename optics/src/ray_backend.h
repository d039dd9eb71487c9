#pragma once
// The seam between the optics and the ray-tracing library (not a public
// header). Everything above it (OpticsScene, MeshScene, the wavefront tracer,
// the renders) sees only this interface: triangle meshes in, batches of rays
// in, float hits out. The Embree backend (embree_backend.cpp) is the one
// implementation; a GPU backend (OptiX/CUDA) would implement the same class,
// see docs/optics-backend.md. No library type appears here.
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/ray.h"

namespace anamorph::optics::backend {

// Extra configuration for the backend's device, from this environment
// variable: for Embree it is appended to "verbose=0" (e.g.
// ANAMORPH_EMBREE_CONFIG=isa=sse4.2 or isa=avx2 runs the optics on that
// instruction set; Embree picks the best the CPU has otherwise).
inline constexpr const char* kDeviceConfigVariable = "ANAMORPH_EMBREE_CONFIG";

// One ray of a batch, kept in double; the backend rounds to its own precision.
using RayQuery = RaySegment;

// The nearest crossing found by the backend, in its own (single) precision:
// which mesh and face, the barycentrics (u, v) of the face's second and third
// corners, and the ray parameter. geometry = -1: no hit.
struct TriangleHit {
  int geometry = -1;
  int face = -1;
  float u = 0, v = 0, t = 0;
};

struct BvhOptions {
  // Watertight traversal and intersection (no ray slips between two faces
  // sharing an edge), at some cost in speed.
  bool robust = true;
  // A quicker build for a BVH that lives for a few hundred thousand rays (a
  // deformed sculpture rebuilt per evaluation), traded for slower traversal.
  bool fast_build = false;
};

// A bounding volume hierarchy over triangle meshes. Built once (Add, then
// Commit), then queried from any number of threads at once. Batches are
// answered as the backend likes best (Embree: packets of 16); the answer for
// one ray never depends on the other rays of its batch beyond the tie between
// two faces at exactly the same float distance (a shared edge).
class TriangleBvh {
 public:
  explicit TriangleBvh(const BvhOptions& options);
  ~TriangleBvh();
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;

  // Adds a copy of the mesh (in the backend's precision); returns its geometry id (0, 1, ...).
  int Add(const mesh::TriMesh& mesh);
  // Builds the hierarchy; no Add after this.
  void Commit();
  bool empty() const { return geometries_ == 0; }

  // Nearest hit of every ray; hits.size() == rays.size().
  void Intersect(std::span<const RayQuery> rays, std::span<TriangleHit> hits) const;
  // Whether anything lies along each ray in (t_min, t_max).
  void Occluded(std::span<const RayQuery> rays, std::span<std::uint8_t> occluded) const;
  // One ray, for the rare scalar queries (containment probes, retries).
  TriangleHit Intersect(const RayQuery& ray) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int geometries_ = 0;
  bool fast_build_ = false;
};

// Double-precision ray/triangle distance (Moller-Trumbore) for refining a
// float hit; returns false when the ray is parallel to the triangle.
bool RefineTriangleHit(const mesh::TriMesh& mesh, int face, const Ray& ray, double& t, double& u, double& v);

// The device configuration string the backend uses (for messages and tests).
std::string DeviceConfig();

}  // namespace anamorph::optics::backend
