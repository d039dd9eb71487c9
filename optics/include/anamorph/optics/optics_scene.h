#pragma once
// The optical elements of an installation, ready for ray queries. Meshes go
// through the ray backend's BVH (Embree; see docs/optics-backend.md) and are
// then refined in double precision; analytic shapes are intersected exactly.
// Thread-safe for concurrent queries.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "anamorph/optics/optical_element.h"
#include "anamorph/optics/ray.h"

namespace anamorph::optics {

struct SurfaceHit {
  int element = -1;
  int primitive = -1;  // face of a mesh element, patch of an analytic one
  double t = 0;
  // Where the ray crosses the traced surface itself: equals t unless
  // smoothing moved the hit off the triangle (up to half its sagitta).
  double surface_t = 0;
  Eigen::Vector3d point;
  Eigen::Vector3d shading_normal;    // unit; interpolated vertex normal, or exact
  Eigen::Vector3d geometric_normal;  // unit; outward by winding or gradient
};

struct QueryOptions {
  double t_min = 0;  // hits closer than this are ignored on every element
  double t_max = std::numeric_limits<double>::infinity();
  // Hits on `skip_element` closer than `skip_below` are self-hits of the
  // surface the ray just left and are ignored.
  int skip_element = -1;
  double skip_below = 0;
  // Replace a mesh hit by the point along the ray minimising the barycentric
  // blend of the three vertex quadrics (paper §4), making the result nearly
  // independent of the triangulation.
  bool smoothing = true;
};

class OpticsScene {
 public:
  explicit OpticsScene(std::vector<OpticalElement> elements);
  ~OpticsScene();
  OpticsScene(const OpticsScene&) = delete;
  OpticsScene& operator=(const OpticsScene&) = delete;

  std::optional<SurfaceHit> Intersect(const Ray& ray, const QueryOptions& options) const;
  // Whether any element lies along the ray in (max(t_min, skip_below), t_max):
  // a cheaper any-hit query for rays that usually leave the optics.
  bool Occluded(const Ray& ray, const QueryOptions& options) const;
  // The same two queries for a batch of rays, each with its own options
  // (hits.size() == rays.size()): traced together (packets), with the same
  // answers as one call per ray. This is what the wavefront tracer uses.
  void Intersect(std::span<const Ray> rays, std::span<const QueryOptions> options,
                 std::span<std::optional<SurfaceHit>> hits) const;
  void Occluded(std::span<const Ray> rays, std::span<const QueryOptions> options,
                std::span<std::uint8_t> occluded) const;
  // Nearest hit on one element with t in (t_min, t_max): finds interfaces
  // that coincide with another (glass wall against water).
  std::optional<SurfaceHit> IntersectElement(int element, const Ray& ray, double t_min, double t_max,
                                             bool smoothing) const;
  // Whether `point` lies inside the closed element, by the parity of probe
  // rays of its own: a probe that passes within float precision of an edge or
  // vertex, or starts on the surface, is discarded and another direction
  // taken. nullopt when no two probes agree (the point is on the surface).
  std::optional<bool> Contains(int element, const Eigen::Vector3d& point) const;
  // Contains(), with a point on the surface counted as inside.
  bool Inside(int element, const Eigen::Vector3d& point) const;
  // The medium at `point`: the innermost closed dielectric containing it (the
  // one with the smallest bounding box, so water modelled overlapping its
  // jar's wall is water), -1 for air, nullopt when undecidable.
  std::optional<int> MediumAt(const Eigen::Vector3d& point) const {
    // Without dielectrics it is air everywhere: the tracer asks per ray, so no
    // call. An int until here: an optional merged from two paths is built in
    // memory and read back wide, which stalls on store forwarding.
    const int medium = has_media_ ? MediumAmongDielectrics(point) : -1;
    if (medium == kUndecidableMedium) return std::nullopt;
    return medium;
  }

  const std::vector<OpticalElement>& elements() const { return elements_; }
  // Diagonal of the elements' bounding box: the length scale for tolerances.
  double scale() const { return scale_; }
  // Surfaces closer than this (measured across them) cannot be told apart in
  // Embree's single precision: 16 float epsilons of the largest coordinate.
  double resolution() const { return resolution_; }

 private:
  // MediumAt's answer with dielectrics present; kUndecidableMedium for nullopt.
  static constexpr int kUndecidableMedium = -2;
  int MediumAmongDielectrics(const Eigen::Vector3d& point) const;

  struct Impl;
  std::vector<OpticalElement> elements_;
  bool has_media_ = false;  // any dielectric element
  double scale_ = 1;
  double resolution_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anamorph::optics
