#include "anamorph/optics/optics_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "anamorph/mesh/bounding_box.h"
#include "ray_backend.h"

namespace anamorph::optics {

struct OpticsScene::Impl {
  backend::TriangleBvh meshes{backend::BvhOptions{}};          // every mesh element
  std::vector<int> element_of_geometry;       // backend geometry id -> element
  std::map<int, std::unique_ptr<backend::TriangleBvh>> single;  // element -> BVH of that element alone
  std::vector<std::pair<int, int>> patches;   // (element, patch) of analytic elements
  std::vector<Eigen::AlignedBox3d> boxes;     // element -> bounding box, grown by the resolution
  std::vector<double> box_volume;             // element -> volume of its box (innermost = smallest)
  std::vector<int> dielectrics;               // the elements that are media, in order
};

namespace {

// Turns a float backend hit on `face` into a double-precision surface hit.
SurfaceHit MeshSurfaceHit(const OpticalElement& element, int index, int face, const Ray& ray, double t, double u,
                          double v, bool smoothing) {
  const mesh::TriMesh& m = element.mesh;
  backend::RefineTriangleHit(m, face, ray, t, u, v);
  const double surface_t = t;
  Eigen::Vector3d bary(1 - u - v, u, v);
  bary = bary.cwiseMax(0.0);
  bary /= bary.sum();
  const int i0 = m.F(face, 0), i1 = m.F(face, 1), i2 = m.F(face, 2);
  const Eigen::Vector3d p0 = m.V.row(i0), p1 = m.V.row(i1), p2 = m.V.row(i2);
  SurfaceHit hit;
  hit.element = index;
  hit.primitive = face;
  hit.geometric_normal = (p1 - p0).cross(p2 - p0).normalized();
  const int corner[3] = {i0, i1, i2};
  if (smoothing) {
    // Paper §4: minimise sum_k bary_k (n_k . (x - v_k))^2 along x = o + s d
    // (Garland-Heckbert planes through each vertex along its normal).
    double num = 0, den = 0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d n = m.N.row(corner[k]);
      const double a = n.dot(ray.origin - m.V.row(corner[k]).transpose()), c = n.dot(ray.direction);
      num += bary[k] * a * c;
      den += bary[k] * c * c;
    }
    if (den > 1e-12) {
      const double s = -num / den;
      // One square root, exactly the longest edge (sqrt is monotonic and correctly rounded).
      const double edge = std::sqrt(std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()}));
      if (std::abs(s - t) < edge) {  // grazing rays keep the triangle hit
        // The tangent-plane quadrics overshoot a curved surface by as much as
        // the flat triangle falls short of it (to second order in the edge
        // length), so the hit goes halfway: exact to fourth order on a sphere.
        t = 0.5 * (s + t);
        // Interpolate the normal where the smoothed point projects onto the
        // triangle, so the bounce direction belongs to the smoothed point.
        const Eigen::Vector3d x = ray.origin + t * ray.direction;
        const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0, w = x - p0;
        const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), det = d11 * d22 - d12 * d12;
        if (det > 0) {
          const double bu = (d22 * w.dot(e1) - d12 * w.dot(e2)) / det, bv = (d11 * w.dot(e2) - d12 * w.dot(e1)) / det;
          bary = Eigen::Vector3d(1 - bu - bv, bu, bv);
        }
      }
    }
  }
  hit.t = t;
  hit.surface_t = surface_t;
  hit.point = ray.origin + t * ray.direction;
  Eigen::Vector3d n = bary[0] * m.N.row(i0) + bary[1] * m.N.row(i1) + bary[2] * m.N.row(i2);
  if (!(n.squaredNorm() > 0)) n = hit.geometric_normal;
  n.normalize();
  hit.shading_normal = n.dot(hit.geometric_normal) < 0 ? Eigen::Vector3d(-n) : n;
  return hit;
}

SurfaceHit PatchSurfaceHit(const OpticalElement& element, int index, int patch, const Ray& ray, double t) {
  SurfaceHit hit;
  hit.element = index;
  hit.primitive = patch;
  hit.t = t;
  hit.surface_t = t;
  hit.point = ray.origin + t * ray.direction;
  hit.geometric_normal = element.patches[patch].Normal(hit.point);
  hit.shading_normal = hit.geometric_normal;
  return hit;
}

// Mesh hits for a batch of rays of `bvh`, with the self-hits next to each
// ray's origin skipped (options[i].skip_element closer than skip_below): the
// rays that met one are cast again from just past it, together. `only_element`
// names the element when the BVH holds one (element_of_geometry null).
void IntersectMeshes(const backend::TriangleBvh& bvh, const std::vector<int>* element_of_geometry, int only_element,
                     const std::vector<OpticalElement>& elements, std::span<const Ray> rays,
                     std::span<const QueryOptions> options, std::span<std::optional<SurfaceHit>> hits) {
  constexpr int kChunk = 64;  // on the stack: no allocation per query
  const int n = static_cast<int>(rays.size());
  for (int begin = 0; begin < n; begin += kChunk) {
    const int count = std::min(kChunk, n - begin);
    std::array<RaySegment, kChunk> query;
    std::array<backend::TriangleHit, kChunk> raw;
    std::array<int, kChunk> pending;  // ray index of each query
    int pending_count = 0;
    for (int k = 0; k < count; ++k) {
      const int i = begin + k;
      hits[i].reset();
      query[pending_count] = RaySegment{rays[i], options[i].t_min, options[i].t_max};
      pending[pending_count++] = i;
    }
    for (int attempt = 0; attempt < 16 && pending_count > 0; ++attempt) {
      bvh.Intersect(std::span(query.data(), pending_count), std::span(raw.data(), pending_count));
      int again = 0;
      for (int k = 0; k < pending_count; ++k) {
        const int i = pending[k];
        const backend::TriangleHit& h = raw[k];
        if (h.geometry < 0) continue;
        const QueryOptions& o = options[i];
        const int e = element_of_geometry ? (*element_of_geometry)[h.geometry] : only_element;
        if (e == o.skip_element && h.t < o.skip_below) {
          // A self-hit next to the point the ray left (a vertex's one-ring): skip past it.
          query[again] = query[k];
          query[again].t_min = std::nextafter(static_cast<float>(std::max<double>(h.t, query[k].t_min)), INFINITY);
          pending[again++] = i;
          continue;
        }
        SurfaceHit hit = MeshSurfaceHit(elements[e], e, h.face, rays[i], h.t, h.u, h.v, o.smoothing);
        if (hit.t <= o.t_max) hits[i] = hit;
      }
      pending_count = again;
    }
  }
}

}  // namespace

OpticsScene::OpticsScene(std::vector<OpticalElement> elements)
    : elements_(std::move(elements)), impl_(std::make_unique<Impl>()) {
  Eigen::AlignedBox3d box;
  for (const auto& e : elements_) {
    impl_->boxes.push_back(mesh::BoundingBox(e.mesh.V));
    box.extend(impl_->boxes.back());
  }
  scale_ = box.isEmpty() ? 1.0 : std::max(box.diagonal().norm(), 1e-9);
  const double extent = box.isEmpty() ? 1.0 : std::max({scale_, box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()});
  resolution_ = 16 * std::numeric_limits<float>::epsilon() * extent;
  for (auto& b : impl_->boxes) {
    if (!b.isEmpty()) {
      b.min().array() -= resolution_;
      b.max().array() += resolution_;
    }
    impl_->box_volume.push_back(b.isEmpty() ? 0.0 : b.volume());
  }
  for (int i = 0; i < static_cast<int>(elements_.size()); ++i) {
    if (elements_[i].material == Material::kDielectric) impl_->dielectrics.push_back(i);
  }
  has_media_ = !impl_->dielectrics.empty();
  for (int i = 0; i < static_cast<int>(elements_.size()); ++i) {
    const OpticalElement& e = elements_[i];
    if (e.IsAnalytic()) {
      for (int p = 0; p < static_cast<int>(e.patches.size()); ++p) impl_->patches.emplace_back(i, p);
      continue;
    }
    const int id = impl_->meshes.Add(e.mesh);
    if (static_cast<int>(impl_->element_of_geometry.size()) <= id) impl_->element_of_geometry.resize(id + 1, -1);
    impl_->element_of_geometry[id] = i;
    if (e.closed || e.material == Material::kDielectric) {  // for inside tests and media
      auto alone = std::make_unique<backend::TriangleBvh>(backend::BvhOptions{});
      alone->Add(e.mesh);
      alone->Commit();
      impl_->single[i] = std::move(alone);
    }
  }
  impl_->meshes.Commit();
}

OpticsScene::~OpticsScene() = default;

std::optional<SurfaceHit> OpticsScene::Intersect(const Ray& ray, const QueryOptions& options) const {
  std::optional<SurfaceHit> hit;
  Intersect(std::span(&ray, 1), std::span(&options, 1), std::span(&hit, 1));
  return hit;
}

void OpticsScene::Intersect(std::span<const Ray> rays, std::span<const QueryOptions> options,
                            std::span<std::optional<SurfaceHit>> hits) const {
  if (!impl_->meshes.empty()) {
    IntersectMeshes(impl_->meshes, &impl_->element_of_geometry, -1, elements_, rays, options, hits);
  } else {
    std::fill(hits.begin(), hits.end(), std::nullopt);
  }
  for (const auto& [e, p] : impl_->patches) {
    const QuadricPatch& patch = elements_[e].patches[p];
    for (size_t i = 0; i < rays.size(); ++i) {
      const QueryOptions& o = options[i];
      const double t_min = e == o.skip_element ? std::max(o.skip_below, o.t_min) : o.t_min;
      const double t_max = hits[i] ? hits[i]->t : o.t_max;
      if (auto t = patch.Intersect(rays[i].origin, rays[i].direction, t_min, t_max)) {
        hits[i] = PatchSurfaceHit(elements_[e], e, p, rays[i], *t);
      }
    }
  }
}

bool OpticsScene::Occluded(const Ray& ray, const QueryOptions& options) const {
  std::uint8_t occluded = 0;
  Occluded(std::span(&ray, 1), std::span(&options, 1), std::span(&occluded, 1));
  return occluded != 0;
}

void OpticsScene::Occluded(std::span<const Ray> rays, std::span<const QueryOptions> options,
                           std::span<std::uint8_t> occluded) const {
  constexpr int kChunk = 64;
  const int n = static_cast<int>(rays.size());
  for (int begin = 0; begin < n; begin += kChunk) {
    const int count = std::min(kChunk, n - begin);
    std::array<RaySegment, kChunk> query;
    for (int k = 0; k < count; ++k) {
      const QueryOptions& o = options[begin + k];
      query[k] = RaySegment{rays[begin + k], std::max(o.t_min, o.skip_below), o.t_max};
    }
    const std::span<std::uint8_t> out = occluded.subspan(begin, count);
    impl_->meshes.Occluded(std::span(query.data(), count), out);
    for (const auto& [e, p] : impl_->patches) {
      const QuadricPatch& patch = elements_[e].patches[p];
      for (int k = 0; k < count; ++k) {
        if (!out[k] && patch.Intersect(query[k].ray.origin, query[k].ray.direction, query[k].t_min, query[k].t_max)) {
          out[k] = 1;
        }
      }
    }
  }
}

std::optional<SurfaceHit> OpticsScene::IntersectElement(int element, const Ray& ray, double t_min, double t_max,
                                                        bool smoothing) const {
  const OpticalElement& e = elements_[element];
  if (!e.IsAnalytic()) {
    const auto it = impl_->single.find(element);
    if (it == impl_->single.end()) return std::nullopt;
    QueryOptions options;
    options.t_min = std::max(0.0, t_min);
    options.t_max = t_max;
    options.smoothing = smoothing;
    std::optional<SurfaceHit> hit;
    IntersectMeshes(*it->second, nullptr, element, elements_, std::span(&ray, 1), std::span(&options, 1),
                    std::span(&hit, 1));
    return hit;
  }
  std::optional<SurfaceHit> best;
  for (int p = 0; p < static_cast<int>(e.patches.size()); ++p) {
    if (auto t = e.patches[p].Intersect(ray.origin, ray.direction, t_min, best ? best->t : t_max)) {
      best = PatchSurfaceHit(e, element, p, ray, *t);
    }
  }
  return best;
}

namespace {

// Probe directions for parity: irrational, so they do not run along the
// edges or faces of axis-aligned meshes.
const std::array<Eigen::Vector3d, 7>& ProbeDirections() {
  static const std::array<Eigen::Vector3d, 7> directions = [] {
    std::array<Eigen::Vector3d, 7> d = {Eigen::Vector3d(0.5377, 0.6122, 0.5797), Eigen::Vector3d(-0.7071, 0.3183, -0.6314),
                                        Eigen::Vector3d(0.2718, -0.8660, 0.4142), Eigen::Vector3d(-0.3010, -0.4771, -0.8451),
                                        Eigen::Vector3d(0.9031, 0.1761, -0.3927), Eigen::Vector3d(-0.1492, 0.7782, 0.6099),
                                        Eigen::Vector3d(0.6931, -0.2027, -0.6918)};
    for (auto& v : d) v.normalize();
    return d;
  }();
  return directions;
}

// Parity of the crossings of one probe ray with a mesh element, or nullopt
// when the probe is degenerate: it passes within float precision of an edge
// or vertex (where two faces, or none, may report the crossing) or starts on
// the surface.
std::optional<bool> MeshProbeParity(const backend::TriangleBvh& bvh, const Ray& probe, double too_close) {
  constexpr float kEdgeMargin = 1e-4f;  // barycentric distance from an edge that counts as on it
  float t_near = 0;
  int crossings = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    const backend::TriangleHit h = bvh.Intersect(RaySegment{probe, t_near, std::numeric_limits<double>::infinity()});
    if (h.geometry < 0) return crossings % 2 == 1;
    const float u = h.u, v = h.v;
    if (std::min({u, v, 1 - u - v}) < kEdgeMargin) return std::nullopt;
    if (crossings == 0 && h.t < too_close) return std::nullopt;
    ++crossings;
    t_near = std::nextafter(h.t, INFINITY);
  }
  return std::nullopt;
}

std::optional<bool> PatchProbeParity(const OpticalElement& element, const Ray& probe, double too_close) {
  int crossings = 0;
  double t = 0;
  for (int guard = 0; guard < 1000; ++guard) {
    std::optional<double> nearest;
    for (const QuadricPatch& p : element.patches) {
      if (auto h = p.Intersect(probe.origin, probe.direction, t, nearest ? *nearest : INFINITY)) nearest = h;
    }
    if (!nearest) return crossings % 2 == 1;
    if (crossings == 0 && *nearest < too_close) return std::nullopt;
    ++crossings;
    t = *nearest + 1e-3 * too_close;
  }
  return std::nullopt;
}

}  // namespace

std::optional<bool> OpticsScene::Contains(int element, const Eigen::Vector3d& point) const {
  if (!impl_->boxes[element].contains(point)) return false;
  const OpticalElement& e = elements_[element];
  const backend::TriangleBvh* alone = nullptr;
  if (!e.IsAnalytic()) {
    const auto it = impl_->single.find(element);
    if (it == impl_->single.end()) return std::nullopt;
    alone = it->second.get();
  }
  // Two non-degenerate probes that agree decide; otherwise the majority of all.
  const double too_close = 0.1 * resolution_;
  int inside = 0, outside = 0;
  for (const Eigen::Vector3d& d : ProbeDirections()) {
    const Ray probe{point, d};
    const std::optional<bool> parity = alone ? MeshProbeParity(*alone, probe, too_close) : PatchProbeParity(e, probe, too_close);
    if (!parity) continue;
    ++(*parity ? inside : outside);
    if (inside >= 2 && outside == 0) return true;
    if (outside >= 2 && inside == 0) return false;
  }
  if (inside == outside) return std::nullopt;
  return inside > outside;
}

bool OpticsScene::Inside(int element, const Eigen::Vector3d& point) const {
  return Contains(element, point).value_or(true);
}

int OpticsScene::MediumAmongDielectrics(const Eigen::Vector3d& point) const {
  int medium = -1;
  for (int e : impl_->dielectrics) {
    if (!impl_->boxes[e].contains(point)) continue;
    const std::optional<bool> inside = Contains(e, point);
    if (!inside) return kUndecidableMedium;
    if (*inside && (medium < 0 || impl_->box_volume[e] <= impl_->box_volume[medium])) medium = e;
  }
  return medium;
}

}  // namespace anamorph::optics
