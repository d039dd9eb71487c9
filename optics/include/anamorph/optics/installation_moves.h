#pragma once
// The parameters `anamorph optimize` searches over, and how a parameter
// vector turns into an installation: delta and mu, then (where the
// installation's "optimize" key allows) the viewer's translation (eye and
// look_at together), the sculpture's depth along the eye's line of sight,
// its translation and rotation about its centre, and each optical element's translation and rotation about its
// origin. Moves are offsets from the installation as read.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anamorph/optics/installation.h"
#include "anamorph/optics/pattern_search.h"

namespace anamorph::optics {

class InstallationMoves {
 public:
  // `sculpture_centre` is the centre of the target's box in its own frame;
  // `delta0` the starting delta (the installation's, or its "auto" value).
  InstallationMoves(const Installation& base, const Eigen::Vector3d& sculpture_centre, double delta0);

  const std::vector<SearchParameter>& parameters() const { return parameters_; }
  // Indices of delta and mu (the parameters that keep the intended view).
  std::vector<int> DeformationParameters() const { return {0, 1}; }
  Eigen::VectorXd Start() const;

  Installation Apply(const Eigen::VectorXd& x) const;

  struct Change {
    std::string name;
    double from = 0, to = 0;
  };
  std::vector<Change> Changes(const Eigen::VectorXd& x) const;

 private:
  enum class Group {
    kDelta, kMu, kViewer, kSculptureDepth, kSculptureTranslate, kSculptureRotate, kOpticTranslate, kOpticRotate
  };
  struct Dof {
    Group group;
    int element = 0;  // optical element
    int axis = 0;
  };
  void Add(Group group, int element, int axis, const std::string& name, double min, double max, double start, double step);

  Installation base_;
  Eigen::Vector3d sculpture_centre_;
  std::vector<SearchParameter> parameters_;
  std::vector<Dof> dofs_;
};

}  // namespace anamorph::optics
