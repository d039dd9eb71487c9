#include "anamorph/optics/render.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <vector>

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

// The image in square tiles of kTile^2 pixels, each traced as one batch:
// small enough for its rays' state to stay in the cache, and ordered in 4 x 4
// blocks so each packet of 16 rays is a compact bundle. The simple
// partitioner keeps the tiles (and so the batches) the same whatever the
// thread count. `fn(pixels, rays)` gets the pixel indices and their rays.
constexpr int kTile = 16;

template <typename TileFn>
void ForEachTile(const Camera& camera, TileFn&& fn) {
  const int w = camera.width(), h = camera.height();
  const int tiles_x = (w + kTile - 1) / kTile, tiles_y = (h + kTile - 1) / kTile;
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
      [&](const tbb::blocked_range<int>& range) {
        // Scratch kept per thread: warm memory, no allocation per tile (the
        // body runs to its end without waiting, so no other tile interleaves).
        thread_local std::vector<int> pixels;
        thread_local std::vector<Ray> rays;
        for (int tile = range.begin(); tile != range.end(); ++tile) {
          const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
          pixels.clear();
          rays.clear();
          for (int by = y0; by < std::min(y0 + kTile, h); by += 4) {
            for (int bx = x0; bx < std::min(x0 + kTile, w); bx += 4) {
              for (int y = by; y < std::min(by + 4, h); ++y) {
                for (int x = bx; x < std::min(bx + 4, w); ++x) {
                  pixels.push_back(y * w + x);
                  rays.push_back(camera.PixelRay(x + 0.5, y + 0.5));
                }
              }
            }
          }
          fn(pixels, rays);
        }
      },
      tbb::simple_partitioner());
}

}  // namespace

ViewBuffer RenderIntended(const MeshScene& target, const Camera& camera) {
  ViewBuffer b = Allocate(camera, false);
  ForEachTile(camera, [&](const std::vector<int>& pixels, const std::vector<Ray>& rays) {
    thread_local std::vector<RaySegment> segments;
    thread_local std::vector<std::optional<MeshHit>> hits;
    segments.resize(rays.size());
    hits.resize(rays.size());
    for (size_t k = 0; k < rays.size(); ++k) segments[k] = RaySegment{rays[k]};
    target.Intersect(segments, hits);
    for (size_t k = 0; k < rays.size(); ++k) {
      if (!hits[k]) continue;
      const int i = pixels[k];
      b.face[i] = hits[k]->face;
      b.u[i] = static_cast<float>(hits[k]->u);
      b.v[i] = static_cast<float>(hits[k]->v);
    }
  });
  return b;
}

ViewBuffer RenderPhysical(const OpticsScene& optics, const MeshScene& deformed, const Camera& camera,
                          const TraceOptions& options) {
  ViewBuffer b = Allocate(camera, true);
  ForEachTile(camera, [&](const std::vector<int>& pixels, const std::vector<Ray>& rays) {
    thread_local std::vector<double> unlimited;
    thread_local std::vector<TracedPath> paths;
    unlimited.assign(rays.size(), std::numeric_limits<double>::infinity());
    paths.resize(rays.size());  // TracePaths resets each entry
    TracePaths(optics, &deformed, rays, unlimited, options, paths);
    for (size_t k = 0; k < rays.size(); ++k) {
      const TracedPath& path = paths[k];
      const int i = pixels[k];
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
    }
  });
  return b;
}

}  // namespace anamorph::optics
