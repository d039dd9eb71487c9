#include "anamorph/optics/optimize_defaults.h"

#include <algorithm>
#include <cmath>

namespace anamorph::optics {
namespace {

// The extent of `box` along `direction` seen from `from`: [nearest, furthest].
std::pair<double, double> DepthRange(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& from,
                                     const Eigen::Vector3d& direction) {
  double lo = INFINITY, hi = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const double t = (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - from).dot(direction);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return {lo, hi};
}

}  // namespace

bool IsRefractive(const Installation& installation) {
  return std::all_of(installation.optics.begin(), installation.optics.end(),
                     [](const ElementSpec& e) { return e.material == Material::kDielectric; });
}

OptimizeSpec EffectiveOptimizeSpec(const Installation& installation, const Eigen::AlignedBox3d& optics_box,
                                   const Eigen::AlignedBox3d& target_box, double sight_front_mm,
                                   const RefractiveDefaults& defaults) {
  OptimizeSpec spec = installation.optimize;
  if (spec.given) return spec;
  const Eigen::Vector3d eye = installation.viewer.eye;
  const Eigen::Vector3d sight = (target_box.center() - eye).normalized();
  if (installation.deformation.placement == VertexPlacement::kStereo) {
    // Both eyes are served only near the optics' surface (a convex mirror
    // forms images within its focal distance): the target may come as far
    // forward as the optics' surface on its line of sight, and as far back.
    const double front = std::isfinite(sight_front_mm) ? sight_front_mm : DepthRange(optics_box, eye, sight).first;
    const double behind = (target_box.center() - eye).norm() - front;
    spec.sculpture_depth_mm = std::max(std::abs(behind), 0.25 * target_box.diagonal().norm());
  }
  if (!IsRefractive(installation)) return spec;
  // Depth: up to most of the gap between the glass and the target, so the
  // target never reaches into the glass; a target that already overlaps the
  // optics' box gets a quarter of its own size.
  const double gap = DepthRange(target_box, eye, sight).first - DepthRange(optics_box, eye, sight).second;
  spec.sculpture_depth_mm =
      std::max({spec.sculpture_depth_mm, defaults.depth_fraction * gap, 0.25 * target_box.diagonal().norm()});
  spec.sculpture.rotate_deg = Eigen::Vector3d::Constant(defaults.rotate_deg);
  const Eigen::Vector3d size = optics_box.sizes();
  spec.viewer_translate_mm = Eigen::Vector3d(0, 0, defaults.eye_height_fraction * size.z());
  // The plinth: from the optics' centre back along the horizontal axis the
  // eye looks along, as wide and high as the optics plus a margin each side.
  const int along = std::abs(sight.x()) > std::abs(sight.y()) ? 0 : 1;
  const double sign = sight[along] >= 0 ? 1 : -1;
  Eigen::Vector3d lo = optics_box.min() - defaults.plinth_margin * size;
  Eigen::Vector3d hi = optics_box.max() + defaults.plinth_margin * size;
  const double centre = optics_box.center()[along];
  const double reach = defaults.plinth_depth * optics_box.diagonal().norm();
  lo[along] = sign > 0 ? centre : centre - reach;
  hi[along] = sign > 0 ? centre + reach : centre;
  spec.workspace = Eigen::AlignedBox3d(lo, hi);
  return spec;
}

}  // namespace anamorph::optics
