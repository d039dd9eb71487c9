#include "anamorph/optics/trace_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

// Casts the segment that starts at the ray's origin, and checks it by a
// containment query just before the surface it meets: the medium there must
// be the one the ray is in. Embree's single precision can miss a ray passing
// exactly through a vertex shared by two meshes; the same line is then cast
// again from points further back, whose rounding differs. False when the
// segment stays inconsistent: a surface is missing, or a mesh is open.
// `smoothed_by` is how far smoothing moved the origin off the surface it
// left: a hit that close is that surface again, checked as an interface.
bool CastSegment(const OpticsScene& scene, const Ray& ray, const QueryOptions& query, int medium, double smoothed_by,
                 std::optional<SurfaceHit>& hit) {
  for (int attempt = 0; attempt < 4; ++attempt) {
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
    if (medium < 0 && !hit) return true;  // leaving the optics through air
    if (!hit) continue;                   // leaving them from inside glass
    const double start = std::max(query.t_min, 4 * smoothed_by + scene.resolution());
    const double end = std::min(hit->t, hit->surface_t);
    if (end <= start) return true;
    const double before = end - std::min(0.5 * (end - start), 10 * scene.resolution());
    if (scene.MediumAt(ray.origin + before * ray.direction) == medium) return true;
  }
  return false;
}

}  // namespace

void TraceOptions::Check() const {
  if (max_bounces < 1 || max_bounces > 64) {
    throw Error("deformation.max_bounces = " + std::to_string(max_bounces) + ": must be in 1..64");
  }
}

TracedPath TracePath(const OpticsScene& scene, const MeshScene* occluder, const Ray& start, double first_segment_t_max,
                     const TraceOptions& options) {
  TracedPath path;
  Ray ray = start;
  QueryOptions query;
  query.t_max = first_segment_t_max;
  query.smoothing = options.smoothing;
  // The medium the ray is in is always found by asking which closed
  // dielectrics contain a point, never by counting crossings: a crossing
  // missed or counted twice (a ray through an edge) cannot corrupt it.
  std::optional<int> medium = scene.MediumAt(ray.origin);
  auto fail = [&] {
    path.last_origin = ray.origin;
    path.last_direction = ray.direction;
    path.end = PathEnd::kFailed;
    return path;
  };
  if (!medium) return fail();
  double smoothed_by = 0;
  // Crossings that change nothing (a surface met again right after the
  // interface it belongs to) are not interactions, but are bounded too.
  for (int step = 0; step < 4 * options.max_bounces + 16; ++step) {
    // After an interaction most rays leave the optics: an any-hit query says so cheaply.
    if (occluder == nullptr && path.bounces > 0 && *medium < 0 && !scene.Occluded(ray, query)) {
      path.last_origin = ray.origin;
      path.last_direction = ray.direction;
      path.end = PathEnd::kEscaped;
      return path;
    }
    std::optional<SurfaceHit> hit;
    if (!CastSegment(scene, ray, query, *medium, smoothed_by, hit)) return fail();
    if (occluder != nullptr) {
      const double t_limit = hit ? hit->t : query.t_max;
      if (auto o = occluder->Intersect(ray, 0.0, t_limit)) {
        path.end = PathEnd::kOccluder;
        path.occluder_hit = *o;
        path.last_origin = ray.origin;
        path.last_direction = ray.direction;
        return path;
      }
    }
    path.last_origin = ray.origin;
    path.last_direction = ray.direction;
    if (!hit) {
      path.end = PathEnd::kEscaped;
      return path;
    }
    if (path.bounces >= options.max_bounces) {
      path.end = PathEnd::kMaxBounces;
      return path;
    }
    const Interaction in = Interact(scene, ray, *hit, *medium);
    if (in.outcome == Interaction::kFailed) return fail();
    medium = in.medium_after;
    if (in.outcome == Interaction::kNothing) {
      // Nothing changes optically here: go on along the same ray, past it.
      query.t_min = in.t_past;
      query.skip_element = -1;
      smoothed_by = 0;
      continue;
    }
    const Eigen::Vector3d& next = in.direction;
    const PathEvent& event = in.event;
    if (event.kind != EventKind::kRefract) ++path.reflections;
    if (event.kind == EventKind::kTotalInternalReflection) path.tir = true;
    const int from = in.from, to = in.to;  // for the signature
    if (!path.first_hit) path.first_hit = hit->point;
    if (path.bounces < TracedPath::kStoredEvents) path.events[path.bounces] = event;
    path.signature = HashEvent(path.signature, from, to, event.kind);
    ++path.bounces;
    // The next ray starts exactly at the double-precision hit: offsetting it
    // along the normal would shift the ray line itself (by ~1e-6 of the
    // coordinates). Self-hits of the surface just left are skipped instead.
    ray.origin = hit->point;
    ray.direction = next.normalized();
    smoothed_by = std::abs(hit->t - hit->surface_t);
    query.t_max = std::numeric_limits<double>::infinity();
    // Surfaces this close were just crossed as one interface; the surface
    // left is skipped a little further, past its one-ring neighbours (and
    // past the point smoothing moved the hit to).
    query.t_min = scene.resolution();
    query.skip_element = hit->element;
    query.skip_below = 1e-5 * scene.scale();
  }
  path.end = PathEnd::kMaxBounces;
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
