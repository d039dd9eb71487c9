#include "anamorph/optics/trace_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/snell.h"

namespace anamorph::optics {
namespace {

// The surfaces crossed at one interface: the hit and every other dielectric
// element crossed within the scene's resolution of it (a glass wall against
// the water it holds). Each element counts once however many of its faces
// report the crossing (a ray through a shared edge or vertex).
struct Interface {
  int element = -1;    // lowest element index among them: the same whichever Embree reports first
  int crossed = 0;     // distinct elements
  double t_past = 0;   // a point past all of them along the ray, where the medium beyond is queried
};

Interface FindInterface(const OpticsScene& scene, const Ray& ray, const SurfaceHit& hit) {
  // Measured across the surface: along a slanted ray the same gap is longer.
  const double window = scene.resolution() / std::max(std::abs(ray.direction.dot(hit.geometric_normal)), 0.05);
  Interface face;
  face.element = hit.element;
  face.crossed = 1;
  double t_end = hit.surface_t;
  for (int other = 0; other < static_cast<int>(scene.elements().size()); ++other) {
    if (other == hit.element || scene.elements()[other].material != Material::kDielectric) continue;
    if (auto twin = scene.IntersectElement(other, ray, hit.surface_t - window, hit.surface_t + window, false)) {
      face.element = std::min(face.element, other);
      ++face.crossed;
      t_end = std::max(t_end, twin->t);
    }
  }
  face.t_past = std::max(t_end, hit.t) + 0.5 * window;
  return face;
}

double IndexOf(const OpticsScene& scene, int element) {
  return element < 0 ? 1.0 : scene.elements()[element].ior;
}

// A path's signature hashes, per interaction, what it is between: the mirror,
// or the media on both sides of a dielectric interface (not which of two
// coincident surfaces was reported), and its kind.
std::uint64_t HashEvent(std::uint64_t h, int from, int to, EventKind kind) {
  const std::uint64_t value = (static_cast<std::uint64_t>(from + 1) << 24) | (static_cast<std::uint64_t>(to + 1) << 8) |
                              static_cast<std::uint64_t>(kind);
  h ^= value + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h == 0 ? 1 : h;
}

// What one surface hit does to the ray.
struct Interaction {
  enum Outcome { kFailed, kNothing, kBent } outcome = kFailed;
  PathEvent event;
  int from = -1, to = -1;      // what the interaction is between, for the signature
  Eigen::Vector3d direction;   // kBent: the new direction (not normalised)
  int medium_after = -1;       // the medium the ray goes on in
  double t_past = 0;           // kNothing: where along the same ray to go on from
};

// A mirror reflects. A dielectric interface refracts, or reflects totally;
// or changes nothing optically (the same index beyond). kFailed when the
// medium beyond cannot be told, or contradicts the surface's winding.
Interaction Interact(const OpticsScene& scene, const Ray& ray, const SurfaceHit& hit, int medium) {
  const OpticalElement& element = scene.elements()[hit.element];
  const Eigen::Vector3d& d = ray.direction;
  Interaction in;
  in.event = PathEvent{hit.element, EventKind::kReflect};
  in.from = in.to = hit.element;
  in.medium_after = medium;
  if (element.material == Material::kMirror) {
    in.direction = Reflect(d, hit.shading_normal);
    // An interpolated normal can send a grazing ray through the surface: use the true one.
    if (in.direction.dot(hit.geometric_normal) * d.dot(hit.geometric_normal) > 0)
      in.direction = Reflect(d, hit.geometric_normal);
  } else {
    const Interface face = FindInterface(scene, ray, hit);
    const std::optional<int> beyond = scene.MediumAt(ray.origin + face.t_past * d);
    if (!beyond) return in;
    // A lone surface must agree with its winding: past a surface entered
    // there is no air, past one left there is not the same body.
    const double cosine = d.dot(hit.geometric_normal);
    if (face.crossed == 1 && std::abs(cosine) > 0.05 &&
        ((cosine < 0 && *beyond < 0) || (cosine > 0 && *beyond == hit.element))) {
      return in;
    }
    const double n1 = IndexOf(scene, medium), n2 = IndexOf(scene, *beyond);
    if (*beyond == medium || n1 == n2) {
      in.outcome = Interaction::kNothing;
      in.medium_after = *beyond;
      in.t_past = face.t_past;
      return in;
    }
    in.event.element = face.element;
    in.from = medium;
    in.to = *beyond;
    if (auto refracted = Refract(d, hit.shading_normal, n1, n2)) {
      in.direction = *refracted;
      in.event.kind = EventKind::kRefract;
      in.medium_after = *beyond;
    } else {
      in.direction = Reflect(d, hit.shading_normal);
      in.event.kind = EventKind::kTotalInternalReflection;
    }
  }
  if (!in.direction.allFinite()) return in;
  in.outcome = Interaction::kBent;
  return in;
}

// Whether a segment cast from the ray's origin is consistent: checked by a
// containment query just before the surface it meets, the medium there must
// be the one the ray is in. `smoothed_by` is how far smoothing moved the
// origin off the surface it left: a hit that close is that surface again,
// checked as an interface.
bool SegmentConsistent(const OpticsScene& scene, const Ray& ray, const QueryOptions& query, int medium,
                       double smoothed_by, const std::optional<SurfaceHit>& hit) {
  if (!hit) return medium < 0;  // leaving the optics through air; from inside glass, try again
  const double start = std::max(query.t_min, 4 * smoothed_by + scene.resolution());
  const double end = std::min(hit->t, hit->surface_t);
  if (end <= start) return true;
  const double before = end - std::min(0.5 * (end - start), 10 * scene.resolution());
  return scene.MediumAt(ray.origin + before * ray.direction) == medium;
}

// Casts the segment again for a ray whose first cast (attempt 0, made with
// the rest of its batch) was inconsistent. Embree's single precision can miss
// a ray passing exactly through a vertex shared by two meshes; the same line
// is then cast again from points further back, whose rounding differs. False
// when the segment stays inconsistent: a surface is missing, or a mesh is open.
bool CastSegmentAgain(const OpticsScene& scene, const Ray& ray, const QueryOptions& query, int medium,
                      double smoothed_by, std::optional<SurfaceHit>& hit) {
  for (int attempt = 1; attempt < 4; ++attempt) {
    const double shift = attempt * 1e-3 * scene.scale();
    QueryOptions shifted = query;
    shifted.t_min += shift;
    shifted.t_max += shift;
    shifted.skip_below += shift;
    hit = scene.Intersect(Ray{ray.origin - shift * ray.direction, ray.direction}, shifted);
    if (hit) {
      hit->t -= shift;
      hit->surface_t -= shift;
    }
    if (SegmentConsistent(scene, ray, query, medium, smoothed_by, hit)) return true;
  }
  return false;
}

// Where one path of a batch stands between two of its segments.
struct Walker {
  Ray ray;
  QueryOptions query;
  int medium = -1;
  double smoothed_by = 0;
};

// Ends a path at the ray it is on.
void End(TracedPath& path, const Walker& w, PathEnd end) {
  path.last_origin = w.ray.origin;
  path.last_direction = w.ray.direction;
  path.end = end;
}

// The scratch space of one batch, reused from step to step.
struct Wavefront {
  std::vector<int> index;  // path of each entry below
  std::vector<Ray> rays;
  std::vector<QueryOptions> queries;
  std::vector<std::optional<SurfaceHit>> hits;
  std::vector<std::uint8_t> occluded;
  std::vector<RaySegment> segments;
  std::vector<std::optional<MeshHit>> occluder_hits;
  void Gather(const std::vector<Walker>& walkers, const std::vector<int>& active) {
    index = active;
    rays.resize(active.size());
    queries.resize(active.size());
    for (size_t k = 0; k < active.size(); ++k) {
      rays[k] = walkers[active[k]].ray;
      queries[k] = walkers[active[k]].query;
    }
  }
};

}  // namespace

void TraceOptions::Check() const {
  if (max_bounces < 1 || max_bounces > 64) {
    throw Error("deformation.max_bounces = " + std::to_string(max_bounces) + ": must be in 1..64");
  }
}

namespace {

// Every path starts in the medium at its origin, found by asking which
// closed dielectrics contain it, never by counting crossings: a crossing
// missed or counted twice (a ray through an edge) cannot corrupt it. Paths
// whose medium cannot be told end at once; the others are `active`.
void StartWalkers(const OpticsScene& scene, std::span<const Ray> rays, std::span<const double> first_segment_t_max,
                  const TraceOptions& options, std::span<TracedPath> paths, std::vector<Walker>& walkers,
                  std::vector<int>& active) {
  const int n = static_cast<int>(rays.size());
  walkers.resize(n);
  active.clear();
  // Copied from a constant: a fresh TracedPath{} is built on the stack in
  // narrow stores and then read back in wide loads, which stalls on store
  // forwarding (half the tracer's own time in a render).
  static const TracedPath kFresh{};
  for (int i = 0; i < n; ++i) {
    paths[i] = kFresh;
    Walker& w = walkers[i];
    w.ray = rays[i];
    w.query = QueryOptions{};
    w.query.t_max = first_segment_t_max[i];
    w.smoothed_by = 0;
    w.query.smoothing = options.smoothing;
    const std::optional<int> medium = scene.MediumAt(w.ray.origin);
    if (!medium) {
      End(paths[i], w, PathEnd::kFailed);
      continue;
    }
    w.medium = *medium;
    active.push_back(i);
  }
}

// After an interaction most rays leave the optics: an any-hit query says so
// cheaply, and those paths end as escaped.
void EndEscapingPaths(const OpticsScene& scene, const std::vector<Walker>& walkers, std::span<TracedPath> paths,
                      std::vector<int>& active, Wavefront& front) {
  thread_local std::vector<int> next, leaving;
  next.clear();
  leaving.clear();
  for (int i : active) (paths[i].bounces > 0 && walkers[i].medium < 0 ? leaving : next).push_back(i);
  if (!leaving.empty()) {
    front.Gather(walkers, leaving);
    front.occluded.resize(leaving.size());
    scene.Occluded(front.rays, front.queries, front.occluded);
    for (size_t k = 0; k < leaving.size(); ++k) {
      if (front.occluded[k]) {
        next.push_back(leaving[k]);
      } else {
        End(paths[leaving[k]], walkers[leaving[k]], PathEnd::kEscaped);
      }
    }
    std::sort(next.begin(), next.end());  // the batch order stays the rays' order
  }
  active.swap(next);
}

// Casts the next segment of every active path as one batch; an inconsistent
// one is cast again, and fails the path if it stays so (front.index[k] = -1).
void CastSegments(const OpticsScene& scene, const std::vector<Walker>& walkers, std::span<TracedPath> paths,
                  const std::vector<int>& active, Wavefront& front) {
  front.Gather(walkers, active);
  front.hits.resize(active.size());
  scene.Intersect(front.rays, front.queries, front.hits);
  for (size_t k = 0; k < active.size(); ++k) {
    const Walker& w = walkers[active[k]];
    if (!SegmentConsistent(scene, w.ray, w.query, w.medium, w.smoothed_by, front.hits[k]) &&
        !CastSegmentAgain(scene, w.ray, w.query, w.medium, w.smoothed_by, front.hits[k])) {
      End(paths[active[k]], w, PathEnd::kFailed);
      front.index[k] = -1;
    }
  }
}

// Paths whose segment meets the occluder end there.
void StopAtOccluder(const MeshScene& occluder, const std::vector<Walker>& walkers, std::span<TracedPath> paths,
                    const std::vector<int>& active, Wavefront& front) {
  front.segments.clear();
  for (size_t k = 0; k < active.size(); ++k) {
    if (front.index[k] < 0) continue;
    const Walker& w = walkers[active[k]];
    front.segments.push_back(RaySegment{w.ray, 0.0, front.hits[k] ? front.hits[k]->t : w.query.t_max});
  }
  front.occluder_hits.resize(front.segments.size());
  occluder.Intersect(front.segments, front.occluder_hits);
  for (size_t k = 0, j = 0; k < active.size(); ++k) {
    if (front.index[k] < 0) continue;
    if (const std::optional<MeshHit>& o = front.occluder_hits[j++]) {
      End(paths[active[k]], walkers[active[k]], PathEnd::kOccluder);
      paths[active[k]].occluder_hit = *o;
      front.index[k] = -1;
    }
  }
}

// Each path still going meets its surface: it escapes, stops at the bounce
// limit, fails, or goes on (into `next`) past the surface or bent by it.
void MeetSurfaces(const OpticsScene& scene, const TraceOptions& options, std::vector<Walker>& walkers,
                  std::span<TracedPath> paths, const std::vector<int>& active, const Wavefront& front,
                  std::vector<int>& next) {
  next.clear();
  for (size_t k = 0; k < active.size(); ++k) {
    if (front.index[k] < 0) continue;
    const int i = active[k];
    Walker& w = walkers[i];
    TracedPath& path = paths[i];
    const std::optional<SurfaceHit>& hit = front.hits[k];
    path.last_origin = w.ray.origin;
    path.last_direction = w.ray.direction;
    if (!hit) {
      path.end = PathEnd::kEscaped;
      continue;
    }
    if (path.bounces >= options.max_bounces) {
      path.end = PathEnd::kMaxBounces;
      continue;
    }
    const Interaction in = Interact(scene, w.ray, *hit, w.medium);
    if (in.outcome == Interaction::kFailed) {
      End(path, w, PathEnd::kFailed);
      continue;
    }
    next.push_back(i);
    w.medium = in.medium_after;
    if (in.outcome == Interaction::kNothing) {
      // Nothing changes optically here: go on along the same ray, past it.
      w.query.t_min = in.t_past;
      w.query.skip_element = -1;
      w.smoothed_by = 0;
      continue;
    }
    const PathEvent& event = in.event;
    if (event.kind != EventKind::kRefract) ++path.reflections;
    if (event.kind == EventKind::kTotalInternalReflection) path.tir = true;
    if (!path.first_hit) path.first_hit = hit->point;
    if (path.bounces < TracedPath::kStoredEvents) path.events[path.bounces] = event;
    path.signature = HashEvent(path.signature, in.from, in.to, event.kind);
    ++path.bounces;
    // The next ray starts exactly at the double-precision hit: offsetting it
    // along the normal would shift the ray line itself (by ~1e-6 of the
    // coordinates). Self-hits of the surface just left are skipped instead.
    w.ray.origin = hit->point;
    w.ray.direction = in.direction.normalized();
    w.smoothed_by = std::abs(hit->t - hit->surface_t);
    w.query.t_max = std::numeric_limits<double>::infinity();
    // Surfaces this close were just crossed as one interface; the surface
    // left is skipped a little further, past its one-ring neighbours (and
    // past the point smoothing moved the hit to).
    w.query.t_min = scene.resolution();
    w.query.skip_element = hit->element;
    w.query.skip_below = 1e-5 * scene.scale();
  }
}

}  // namespace

// Wavefront style: all live paths of the batch advance one segment per step,
// and each kind of query of a step (the escape test, the segment cast, the
// occluder) goes to the scene as one batch. Per path this is exactly the
// loop a single ray would run.
void TracePaths(const OpticsScene& scene, const MeshScene* occluder, std::span<const Ray> rays,
                std::span<const double> first_segment_t_max, const TraceOptions& options, std::span<TracedPath> paths) {
  // Scratch kept per thread: warm memory, no allocation per batch (nothing
  // below traces another batch on this thread before this one ends).
  thread_local std::vector<Walker> walkers;
  thread_local std::vector<int> active, next;
  thread_local Wavefront front;
  StartWalkers(scene, rays, first_segment_t_max, options, paths, walkers, active);
  // Crossings that change nothing (a surface met again right after the
  // interface it belongs to) are not interactions, but are bounded too.
  for (int step = 0; step < 4 * options.max_bounces + 16 && !active.empty(); ++step) {
    if (occluder == nullptr) {
      EndEscapingPaths(scene, walkers, paths, active, front);
      if (active.empty()) break;
    }
    CastSegments(scene, walkers, paths, active, front);
    if (occluder != nullptr) StopAtOccluder(*occluder, walkers, paths, active, front);
    MeetSurfaces(scene, options, walkers, paths, active, front, next);
    active.swap(next);
  }
  // Still going after the last step: the last segment recorded stays the one traced.
  for (int i : active) paths[i].end = PathEnd::kMaxBounces;
}

TracedPath TracePath(const OpticsScene& scene, const MeshScene* occluder, const Ray& start, double first_segment_t_max,
                     const TraceOptions& options) {
  TracedPath path;
  TracePaths(scene, occluder, std::span(&start, 1), std::span(&first_segment_t_max, 1), options, std::span(&path, 1));
  return path;
}

std::string DescribePath(const OpticsScene& scene, const TracedPath& path) {
  if (path.bounces == 0) return "direct";
  std::string text;
  for (int i = 0; i < std::min(path.bounces, TracedPath::kStoredEvents); ++i) {
    const PathEvent& e = path.events[i];
    if (!text.empty()) text += " > ";
    text += scene.elements()[e.element].name;
    text += e.kind == EventKind::kReflect ? ":reflect" : e.kind == EventKind::kRefract ? ":refract" : ":TIR";
  }
  if (path.bounces > TracedPath::kStoredEvents) text += " > ...";
  return text;
}

}  // namespace anamorph::optics
