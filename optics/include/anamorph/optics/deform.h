#pragma once
// The anamorphic deformation (paper §3, §3.1, §3.2): every vertex p of the
// target sculpture moves onto the last outgoing ray of the eye-to-p ray, at
// distance delta*D + mu*(d - d_min) from the last interaction, where d is the
// distance from p to the first optical hit and D the target's diagonal.
#include <cstdint>
#include <optional>
#include <vector>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/cap_torn_borders.h"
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
  std::vector<std::int16_t> entry;         // #V, the optical element first met (-1 = none)
};

// Traces the eye-to-vertex ray of every vertex of `target` (world frame), in parallel.
VertexPaths TraceVertexPaths(const OpticsScene& scene, const Eigen::Vector3d& eye, const mesh::TriMesh& target,
                             const TraceOptions& options);

enum class UnmappedPolicy { kKeep, kDrop };

// Where a vertex goes on its ray: delta/mu (the paper's, for one eye) or
// where both eyes' rays meet (stereo_placement.h).
enum class VertexPlacement { kDelta, kStereo };

struct StereoPlacement;

struct DeformOptions {
  std::optional<double> delta;  // fraction of the target's diagonal D; nullopt = "auto" (delta*D = d_min)
  double mu = 1.0;              // scale of the spread of distances
  UnmappedPolicy unmapped = UnmappedPolicy::kKeep;  // keep: left in place; drop: their faces removed
  // A face mapped through the optics whose largest stretch (the larger
  // singular value of the Jacobian of the target-to-deformed map) exceeds
  // this many times the median of the faces that took the same path is torn
  // off. Near a sphere's rim the refracted direction turns fast and these
  // faces become the long tubes that sweep across the view. 0 = no limit.
  double max_stretch = 6.0;
  // Vertices seen through glass only (refracted, never reflected) are kept
  // inside the optics' shadow: moved back along their ray until the eye no
  // longer sees them past the optics, so they are not also seen directly.
  // The view from the eye is unchanged (every point stays on its ray).
  bool keep_in_shadow = true;
  // A closed target torn open (by tearing or stretch limiting) is closed
  // again with caps the eye sees edge-on (cap_torn_borders.h).
  bool cap_torn = true;
  // sculpt: slide the vertices around folds along their rays until the
  // sculpture no longer passes through itself there (resolve_folds.h).
  bool resolve_folds = true;
  VertexPlacement placement = VertexPlacement::kDelta;
  double ipd_mm = 64;       // stereo: distance between the eyes, centred on viewer.eye
  double stereo_blend = 1;  // stereo: 1 = where the rays meet, 0 = delta/mu, between = the blend
  void Check() const;
};

struct DeformResult {
  mesh::TriMesh mesh;  // same vertices in the same order; faces flipped where the image is mirrored,
                       // torn and dropped faces removed
  int total = 0, mapped = 0, unmapped = 0, tir = 0, max_bounces_hit = 0, failed = 0;
  int flipped_faces = 0;
  int torn_faces = 0;    // corners took different paths: removed, the surface tears there
  int dropped_faces = 0; // all corners unmapped with the "drop" policy
  int stretched_faces = 0;  // stretched beyond max_stretch: removed, the surface tears there
  int shadowed_vertices = 0;  // moved back along their ray into the optics' shadow
  int stereo_placed = 0;        // stereo: placed where both eyes' rays meet
  int stereo_unrealisable = 0;  // stereo: seen through the optics, but no position serves both eyes (delta/mu kept)
  std::vector<std::uint8_t> unrealisable_vertex;  // stereo: #V, 1 for those vertices (empty without stereo)
  CapSummary caps;              // cap faces follow the surface's own, from caps.first_cap_face
  double d_min = 0, d_max = 0;  // over mapped vertices, mm
  double diagonal = 0;          // D, mm
};

// The larger singular value of the linear map taking the target triangle
// (a, b, c) to the deformed one (a2, b2, c2), within their planes; 0 for a
// degenerate target triangle.
double FaceStretch(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& a2,
                   const Eigen::Vector3d& b2, const Eigen::Vector3d& c2);

// `scene` and `eye` (optional) let the keep_in_shadow policy test what the
// eye sees directly; without them the policy is not applied. With
// placement = stereo, `stereo` (PlaceForBothEyes of the same target) places
// the vertices it can; it is required then.
DeformResult PlaceDeformedVertices(const mesh::TriMesh& target, const VertexPaths& paths, const DeformOptions& options,
                                   const OpticsScene* scene = nullptr, const Eigen::Vector3d& eye = Eigen::Vector3d::Zero(),
                                   const StereoPlacement* stereo = nullptr);

}  // namespace anamorph::optics
