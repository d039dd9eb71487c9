#include "anamorph/optics/trace_path.h"

#include <algorithm>
#include <cmath>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/snell.h"

namespace anamorph::optics {
namespace {

// Media the ray is inside, innermost (most recently entered) last.
struct MediumStack {
  std::array<int, 8> elements{};
  int size = 0;
  int Top() const { return size > 0 ? elements[size - 1] : -1; }
  void Enter(int e) {
    if (size < static_cast<int>(elements.size())) elements[size++] = e;
  }
  void Leave(int e) {
    for (int i = size - 1; i >= 0; --i) {
      if (elements[i] == e) {
        std::copy(elements.begin() + i + 1, elements.begin() + size, elements.begin() + i);
        --size;
        return;
      }
    }
  }
};

double IndexOf(const OpticsScene& scene, int element) {
  return element < 0 ? 1.0 : scene.elements()[element].ior;
}

std::uint64_t HashEvent(std::uint64_t h, const PathEvent& e) {
  const std::uint64_t value = (static_cast<std::uint64_t>(e.element) << 8) | static_cast<std::uint64_t>(e.kind);
  h ^= value + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h == 0 ? 1 : h;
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
  MediumStack media;
  QueryOptions query;
  query.t_max = first_segment_t_max;
  query.smoothing = options.smoothing;
  // Surfaces closer than this along the ray count as one interface (a glass
  // wall against the water it holds).
  const double coincident = 1e-6 * scene.scale();
  for (;;) {
    // After an interaction most rays leave the optics: an any-hit query says so cheaply.
    if (occluder == nullptr && path.bounces > 0 && !scene.Occluded(ray, query)) {
      path.last_origin = ray.origin;
      path.last_direction = ray.direction;
      path.end = PathEnd::kEscaped;
      return path;
    }
    const std::optional<SurfaceHit> hit = scene.Intersect(ray, query);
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
    if (!path.first_hit) path.first_hit = hit->point;
    const OpticalElement& element = scene.elements()[hit->element];
    const Eigen::Vector3d& d = ray.direction;
    PathEvent event{hit->element, EventKind::kReflect};
    Eigen::Vector3d next;
    if (element.material == Material::kMirror) {
      next = Reflect(d, hit->shading_normal);
      // An interpolated normal can send a grazing ray through the surface: use the true one.
      if (next.dot(hit->geometric_normal) * d.dot(hit->geometric_normal) > 0) next = Reflect(d, hit->geometric_normal);
      ++path.reflections;
    } else {
      MediumStack after = media;
      auto cross = [&](int e, const Eigen::Vector3d& ng) {
        if (d.dot(ng) < 0) after.Enter(e);
        else after.Leave(e);
      };
      cross(hit->element, hit->geometric_normal);
      for (int other = 0; other < static_cast<int>(scene.elements().size()); ++other) {
        if (other == hit->element || scene.elements()[other].material != Material::kDielectric) continue;
        if (auto twin = scene.IntersectElement(other, ray, hit->t - coincident, hit->t + coincident, false)) {
          cross(other, twin->geometric_normal);
        }
      }
      const double n1 = IndexOf(scene, media.Top()), n2 = IndexOf(scene, after.Top());
      if (auto refracted = Refract(d, hit->shading_normal, n1, n2)) {
        next = *refracted;
        event.kind = EventKind::kRefract;
        media = after;
      } else {
        next = Reflect(d, hit->shading_normal);
        event.kind = EventKind::kTotalInternalReflection;
        path.tir = true;
        ++path.reflections;
      }
    }
    if (!next.allFinite()) {
      path.end = PathEnd::kFailed;
      return path;
    }
    if (path.bounces < TracedPath::kStoredEvents) path.events[path.bounces] = event;
    path.signature = HashEvent(path.signature, event);
    ++path.bounces;
    next.normalize();
    // The next ray starts exactly at the double-precision hit: offsetting it
    // along the normal would shift the ray line itself (by ~1e-6 of the
    // coordinates). Self-hits of the surface just left are skipped instead.
    ray.origin = hit->point;
    ray.direction = next;
    query.t_max = std::numeric_limits<double>::infinity();
    // Surfaces this close were just crossed as one interface; the surface
    // left is skipped a little further, past its one-ring neighbours.
    query.t_min = coincident;
    query.skip_element = hit->element;
    query.skip_below = 1e-5 * scene.scale();
  }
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
