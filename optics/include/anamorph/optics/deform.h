#pragma once
// The anamorphic deformation (paper §3, §3.1, §3.2): every vertex p of the
// target sculpture moves onto the last outgoing ray of the eye-to-p ray, at
// distance delta*D + mu*(d - d_min) from the last interaction, where d is the
// distance from p to the first optical hit and D the target's diagonal.
#include <cstdint>
#include <optional>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/trace_path.h"

namespace anamorph::optics {

enum class VertexStatus : std::uint8_t {
  kMapped,      // reached the optics and left them
  kDirect,      // the eye sees it without any optic in between (the paper's hands)
  kMaxBounces,  // still bouncing after max_bounces: placed on its last ray, flagged
  kFailed       // non-finite path (counted, never expected)
};

// The traced ray of every target vertex. Placing vertices from these is
// cheap, so changing delta or mu needs no new trace.
struct VertexPaths {
  std::vector<VertexStatus> status;        // #V
  std::vector<double> distance;            // #V, |p - first hit| (mm)
  mesh::Vertices last_origin;              // #V x 3
  mesh::Vertices last_direction;           // #V x 3, unit
  std::vector<std::uint64_t> signature;    // #V, path signature (0 = direct)
  std::vector<std::uint8_t> bounces;       // #V
  std::vector<std::uint8_t> reflections;   // #V, mirror + TIR reflections
  std::vector<std::uint8_t> tir;           // #V, 1 if total internal reflection occurred
};

// Traces the eye-to-vertex ray of every vertex of `target` (world frame), in parallel.
VertexPaths TraceVertexPaths(const OpticsScene& scene, const Eigen::Vector3d& eye, const mesh::TriMesh& target,
                             const TraceOptions& options);

enum class UnmappedPolicy { kKeep, kDrop };

struct DeformOptions {
  std::optional<double> delta;  // fraction of the target's diagonal D; nullopt = "auto" (delta*D = d_min)
  double mu = 1.0;              // scale of the spread of distances
  UnmappedPolicy unmapped = UnmappedPolicy::kKeep;  // keep: left in place; drop: their faces removed
  void Check() const;
};

struct DeformResult {
  mesh::TriMesh mesh;  // same vertices in the same order; faces flipped where the image is mirrored,
                       // torn and dropped faces removed
  int total = 0, mapped = 0, unmapped = 0, tir = 0, max_bounces_hit = 0, failed = 0;
  int flipped_faces = 0;
  int torn_faces = 0;    // corners took different paths: removed, the surface tears there
  int dropped_faces = 0; // all corners unmapped with the "drop" policy
  double d_min = 0, d_max = 0;  // over mapped vertices, mm
  double diagonal = 0;          // D, mm
};

DeformResult PlaceDeformedVertices(const mesh::TriMesh& target, const VertexPaths& paths, const DeformOptions& options);

}  // namespace anamorph::optics
