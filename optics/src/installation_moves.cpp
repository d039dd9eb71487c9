#include "anamorph/optics/installation_moves.h"

#include <algorithm>

namespace anamorph::optics {
namespace {

const char* const kAxis[3] = {"x", "y", "z"};

}  // namespace

InstallationMoves::InstallationMoves(const Installation& base, const Eigen::Vector3d& sculpture_centre, double delta0)
    : base_(base), sculpture_centre_(sculpture_centre) {
  const OptimizeSpec& o = base.optimize;
  const Interval delta = o.delta ? *o.delta : Interval{delta0 / 4, delta0 * 4};
  const double delta_start = std::clamp(delta0, delta.min, delta.max);
  Add(Group::kDelta, 0, 0, "delta", delta.min, delta.max, delta_start, (delta.max - delta.min) / 4);
  Add(Group::kMu, 0, 0, "mu", o.mu.min, o.mu.max, std::clamp(base.deformation.mu, o.mu.min, o.mu.max),
      (o.mu.max - o.mu.min) / 4);
  const auto add_limits = [&](Group group, int element, const std::string& prefix, const Eigen::Vector3d& limits) {
    for (int a = 0; a < 3; ++a) {
      if (limits[a] > 0) Add(group, element, a, prefix + kAxis[a], -limits[a], limits[a], 0, limits[a] / 2);
    }
  };
  add_limits(Group::kViewer, 0, "viewer.translate_mm.", o.viewer_translate_mm);
  if (o.sculpture_depth_mm > 0) {
    // The first polls reach the bounds: E along the depth is bumpy (each
    // optic's focus sweeps through the sculpture), half-way is no guide.
    Add(Group::kSculptureDepth, 0, 0, "sculpture.depth_mm", -o.sculpture_depth_mm, o.sculpture_depth_mm, 0,
        o.sculpture_depth_mm);
  }
  add_limits(Group::kSculptureTranslate, 0, "sculpture.translate_mm.", o.sculpture.translate_mm);
  add_limits(Group::kSculptureRotate, 0, "sculpture.rotate_deg.", o.sculpture.rotate_deg);
  for (int e = 0; e < static_cast<int>(base.optics.size()); ++e) {
    const std::string name = "optics." + base.optics[e].name + ".";
    add_limits(Group::kOpticTranslate, e, name + "translate_mm.", o.optics.translate_mm);
    add_limits(Group::kOpticRotate, e, name + "rotate_deg.", o.optics.rotate_deg);
  }
}

void InstallationMoves::Add(Group group, int element, int axis, const std::string& name, double min, double max,
                            double start, double step) {
  parameters_.push_back({name, min, max, start, step});
  dofs_.push_back({group, element, axis});
}

Eigen::VectorXd InstallationMoves::Start() const {
  Eigen::VectorXd x(parameters_.size());
  for (size_t i = 0; i < parameters_.size(); ++i) x[i] = parameters_[i].start;
  return x;
}

Installation InstallationMoves::Apply(const Eigen::VectorXd& x) const {
  Installation inst = base_;
  Eigen::Vector3d viewer_move = Eigen::Vector3d::Zero(), sculpture_move = Eigen::Vector3d::Zero(),
                  sculpture_turn = Eigen::Vector3d::Zero();
  double depth = 0;
  for (size_t i = 0; i < dofs_.size(); ++i) {
    const Dof& d = dofs_[i];
    switch (d.group) {
      case Group::kDelta: inst.deformation.delta = x[i]; break;
      case Group::kMu: inst.deformation.mu = x[i]; break;
      case Group::kViewer: viewer_move[d.axis] = x[i]; break;
      case Group::kSculptureDepth: depth = x[i]; break;
      case Group::kSculptureTranslate: sculpture_move[d.axis] = x[i]; break;
      case Group::kSculptureRotate: sculpture_turn[d.axis] = x[i]; break;
      case Group::kOpticTranslate: inst.optics[d.element].placement.translate[d.axis] += x[i]; break;
      case Group::kOpticRotate: inst.optics[d.element].placement.rotate_deg[d.axis] += x[i]; break;
    }
  }
  inst.viewer.eye += viewer_move;
  inst.viewer.look_at += viewer_move;
  // Turn the sculpture about its own centre: keep that centre where the
  // translation alone puts it.
  Placement& p = inst.sculpture.placement;
  const Eigen::Vector3d centre = p.WorldFromLocal() * sculpture_centre_;
  // Depth is along the line from the eye as read through the centre, so the
  // sculpture stays where the eye looks for it and only its distance changes.
  const Eigen::Vector3d line_of_sight = (centre - base_.viewer.eye).normalized();
  p.rotate_deg += sculpture_turn;
  p.translate += centre - p.WorldFromLocal() * sculpture_centre_ + sculpture_move + depth * line_of_sight;
  return inst;
}

std::vector<InstallationMoves::Change> InstallationMoves::Changes(const Eigen::VectorXd& x) const {
  std::vector<Change> changes;
  for (size_t i = 0; i < parameters_.size(); ++i) {
    if (x[i] != parameters_[i].start) changes.push_back({parameters_[i].name, parameters_[i].start, x[i]});
  }
  return changes;
}

}  // namespace anamorph::optics
