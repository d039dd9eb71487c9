#include "anamorph/optics/render.h"

#include <tbb/parallel_for.h>

namespace anamorph::optics {
namespace {

ViewBuffer Allocate(const Camera& camera, bool physical) {
  ViewBuffer b;
  b.width = camera.width();
  b.height = camera.height();
  const size_t n = static_cast<size_t>(b.width) * b.height;
  b.face.assign(n, -1);
  b.u.assign(n, 0.f);
  b.v.assign(n, 0.f);
  if (physical) {
    b.via_optics.assign(n, 0);
    b.signature.assign(n, 0);
    b.entry.assign(n, -1);
    b.tir.assign(n, 0);
    b.max_bounces.assign(n, 0);
  }
  return b;
}

template <typename PixelFn>
void ForEachPixel(const Camera& camera, PixelFn&& fn) {
  tbb::parallel_for(tbb::blocked_range<int>(0, camera.height(), 4), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < camera.width(); ++x) fn(x, y, camera.PixelRay(x + 0.5, y + 0.5));
    }
  });
}

}  // namespace

ViewBuffer RenderIntended(const MeshScene& target, const Camera& camera) {
  ViewBuffer b = Allocate(camera, false);
  ForEachPixel(camera, [&](int x, int y, const Ray& ray) {
    if (auto hit = target.Intersect(ray, 0.0, std::numeric_limits<double>::infinity())) {
      const int i = b.Index(x, y);
      b.face[i] = hit->face;
      b.u[i] = static_cast<float>(hit->u);
      b.v[i] = static_cast<float>(hit->v);
    }
  });
  return b;
}

ViewBuffer RenderPhysical(const OpticsScene& optics, const MeshScene& deformed, const Camera& camera,
                          const TraceOptions& options) {
  ViewBuffer b = Allocate(camera, true);
  ForEachPixel(camera, [&](int x, int y, const Ray& ray) {
    const TracedPath path = TracePath(optics, &deformed, ray, std::numeric_limits<double>::infinity(), options);
    const int i = b.Index(x, y);
    b.via_optics[i] = path.bounces > 0;
    b.signature[i] = path.signature;
    b.entry[i] = static_cast<std::int16_t>(path.bounces > 0 ? path.events[0].element : -1);
    b.tir[i] = path.tir;
    b.max_bounces[i] = path.end == PathEnd::kMaxBounces;
    if (path.end == PathEnd::kOccluder) {
      b.face[i] = path.occluder_hit.face;
      b.u[i] = static_cast<float>(path.occluder_hit.u);
      b.v[i] = static_cast<float>(path.occluder_hit.v);
    }
  });
  return b;
}

}  // namespace anamorph::optics
