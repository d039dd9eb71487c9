#include "anamorph/optics/optimize_spec.h"

#include "anamorph/mesh/error.h"

namespace anamorph::optics {

void OptimizeSpec::Check(const std::string& where) const {
  const auto fail = [&](const std::string& field, const std::string& value, const std::string& rule) {
    throw Error(where + "." + field + " = " + value + ": " + rule);
  };
  if (delta && !(delta->min > 0 && delta->min <= delta->max)) {
    fail("delta", "[" + Str(delta->min) + ", " + Str(delta->max) + "]", "must be [min, max] with 0 < min <= max");
  }
  if (!(mu.min > 0 && mu.min <= mu.max)) {
    fail("mu", "[" + Str(mu.min) + ", " + Str(mu.max) + "]", "must be [min, max] with 0 < min <= max");
  }
  const auto check_limits = [&](const std::string& field, const Eigen::Vector3d& v) {
    if (!(v.array() >= 0).all()) fail(field, "[" + Str(v.x()) + ", " + Str(v.y()) + ", " + Str(v.z()) + "]",
                                      "limits must be >= 0 (0 locks an axis)");
  };
  check_limits("viewer.translate_mm", viewer_translate_mm);
  check_limits("sculpture.translate_mm", sculpture.translate_mm);
  check_limits("sculpture.rotate_deg", sculpture.rotate_deg);
  if (!(sculpture_depth_mm >= 0)) fail("sculpture.depth_mm", Str(sculpture_depth_mm), "must be >= 0 (0 locks it)");
  check_limits("optics.translate_mm", optics.translate_mm);
  check_limits("optics.rotate_deg", optics.rotate_deg);
  if ((sculpture.rotate_deg.array() > 90).any() || (optics.rotate_deg.array() > 90).any()) {
    fail("rotate_deg", "> 90", "rotations are limited to 90 degrees per axis");
  }
  if (workspace && !(workspace->min().array() < workspace->max().array()).all()) {
    fail("workspace", "min/max", "min must be below max on every axis");
  }
  if (max_size_mm && !(*max_size_mm > 0)) fail("max_size_mm", Str(*max_size_mm), "must be > 0");
  if (!(min_coverage >= 0 && min_coverage <= 1)) fail("min_coverage", Str(min_coverage), "must be in [0, 1]");
  if (budget < 1 || budget > 100000) fail("budget", std::to_string(budget), "must be in 1..100000 evaluations");
  if (seed < 0) fail("seed", std::to_string(seed), "must be >= 0");
  zone.grid.Check(where + ".zone");
}

}  // namespace anamorph::optics
