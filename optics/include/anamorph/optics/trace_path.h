#pragma once
// Follows one ray through the optical elements: reflection at mirrors,
// refraction by Snell's law at dielectric interfaces (total internal
// reflection reflects). In nested dielectrics (glass holding water) the medium
// past each interface is found by a containment query at a point beyond it,
// so a ray through a shared edge or vertex, or between surfaces that touch,
// cannot lose track of where it is; a path whose medium cannot be decided
// ends as kFailed rather than bending wrongly.
#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "anamorph/optics/mesh_scene.h"
#include "anamorph/optics/optics_scene.h"

namespace anamorph::optics {

enum class EventKind : std::uint8_t { kReflect, kRefract, kTotalInternalReflection };

struct PathEvent {
  int element = -1;
  EventKind kind = EventKind::kReflect;
};

struct TraceOptions {
  int max_bounces = 8;    // optical interactions before the path is given up
  bool smoothing = true;  // quadric hit smoothing on mesh elements
  void Check() const;
};

enum class PathEnd : std::uint8_t {
  kEscaped,     // left the optics: (last_origin, last_direction) is the outgoing ray
  kOccluder,    // hit the occluder mesh
  kMaxBounces,  // still bouncing after max_bounces interactions
  kFailed       // a non-finite direction, an undecidable medium, a crossing that
                // contradicts the surface's winding, or a ray leaving the optics
                // from inside glass (an open mesh): counted, never bent wrongly
};

struct TracedPath {
  PathEnd end = PathEnd::kEscaped;
  int bounces = 0;      // optical interactions
  int reflections = 0;  // mirror reflections + total internal reflections (handedness flips)
  bool tir = false;
  std::uint64_t signature = 0;  // hash of the (element, kind) sequence; 0 = no interaction
  std::optional<Eigen::Vector3d> first_hit;
  Eigen::Vector3d last_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_direction = Eigen::Vector3d::Zero();
  MeshHit occluder_hit;
  static constexpr int kStoredEvents = 12;
  std::array<PathEvent, kStoredEvents> events{};  // the first events, for reports
};

// `first_segment_t_max` limits the first segment only (the eye-to-vertex ray
// must meet the optics before the vertex). `occluder` may be null.
TracedPath TracePath(const OpticsScene& scene, const MeshScene* occluder, const Ray& ray, double first_segment_t_max,
                     const TraceOptions& options);

// TracePath for a batch of rays (paths.size() == rays.size() ==
// first_segment_t_max.size()), traced together bounce by bounce (wavefront):
// each step's queries of the whole batch go to the scene at once, so the ray
// backend can trace them as packets. Per ray the result is TracePath's.
// Batches of a few hundred coherent rays (neighbouring pixels or vertices)
// trace fastest.
void TracePaths(const OpticsScene& scene, const MeshScene* occluder, std::span<const Ray> rays,
                std::span<const double> first_segment_t_max, const TraceOptions& options, std::span<TracedPath> paths);

// "mirror#0:R > glass#1:T > ..." for a report.
std::string DescribePath(const OpticsScene& scene, const TracedPath& path);

}  // namespace anamorph::optics
