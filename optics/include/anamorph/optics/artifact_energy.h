#pragma once
// E of a candidate installation (paper §3.6): deform the target, render the
// physical view, classify artifacts. Built once per optimisation; the parts
// a candidate shares with earlier ones (the optics scene, the traced vertex
// paths and the intended view for a viewer and sculpture placement) are
// reused, so a change of delta or mu costs one placement and one render
// (one per eye of the installation's optimize.zone when it is enabled).
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/optics/artifacts.h"
#include "anamorph/optics/camera.h"
#include "anamorph/optics/deform.h"
#include "anamorph/optics/render.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/optics_scene.h"
#include "anamorph/optics/stereo_placement.h"

namespace anamorph::optics {

struct Evaluation {
  int R = 0, O = 0, P = 0, D = 0;  // D: disparity, stereo placement only
  double E = 0;
  int mapped = 0, total = 0;  // target vertices seen through the optics
  int intended_pixels = 0;    // sculpture pixels of the intended view
  Eigen::AlignedBox3d box;    // deformed sculpture, mm
  double d_min = 0, diagonal = 0;  // as in DeformResult
  // optimize.zone enabled: the mean E over its eye positions (those outside
  // every closed optic; the design eye's own E included), else equal to E.
  double E_zone = 0;
  int zone_eyes = 0;  // how many eyes E_zone averages (0: the zone is off)
};

// Limits a candidate must satisfy besides the parameter bounds.
struct EnergyConstraints {
  std::optional<Eigen::AlignedBox3d> workspace;
  std::optional<double> max_size_mm;
  int min_mapped = 1;
  int min_intended_pixels = 1;
};

// 0 when `e` satisfies every constraint; otherwise the sum of the relative
// excesses (> 0), and `why` (if given) names the first one violated.
double ConstraintViolation(const Evaluation& e, const EnergyConstraints& c, std::string* why = nullptr);

class ArtifactEnergy {
 public:
  // Renders at width x height (0: the installation's render size).
  ArtifactEnergy(const Installation& base, int width = 0, int height = 0);
  ~ArtifactEnergy();

  // Thread-safe. `candidate` differs from `base` only in viewer, placements,
  // deformation; anything else is taken from `base`.
  Evaluation Evaluate(const Installation& candidate) const;

  // The same evaluation with what an interactive preview shows (E at the
  // design eye only: a zone would cost a preview one render per eye).
  // The target is placed for both eyes whatever the placement, so the
  // preview can show the size stereo placement implies; those traces are
  // cached with the design eye's, so a delta/mu change does not repeat them.
  struct Preview {
    Evaluation evaluation;
    mesh::TriMesh target;    // world frame
    DeformResult deformed;   // deformed.mesh: the deformed sculpture
    ViewBuffer physical;     // faces index deformed.mesh
    ArtifactReport artifacts;
    CameraSpec camera;       // the view rendered
    std::shared_ptr<const StereoPlacement> stereo;  // the target from viewer.eye -/+ ipd_mm/2
    Eigen::AlignedBox3d stereo_box;  // the deformed sculpture's box with full stereo placement (empty as evaluation.box)
    std::string stereo_unavailable;  // why `stereo` is null (only ever with delta/mu: stereo placement fails instead)
  };
  Preview EvaluatePreview(const Installation& candidate) const;

  // The target sculpture in its own frame, as loaded once.
  const mesh::TriMesh& local_sculpture() const { return local_sculpture_; }

 private:
  struct Geometry;
  std::shared_ptr<const Geometry> GeometryFor(const Installation& candidate) const;
  // Fills `p` except p.target, which only a preview needs (a copy of every vertex).
  void EvaluateInto(const Geometry& g, const Installation& candidate, Preview& p, bool zone) const;

  Installation base_;
  mesh::TriMesh local_sculpture_;
  std::shared_ptr<const OpticsScene> base_scene_;
  mutable std::mutex cache_mutex_;
  mutable std::map<std::vector<double>, std::shared_ptr<const Geometry>> cache_;
  mutable std::vector<std::vector<double>> cache_order_;  // oldest first
};

}  // namespace anamorph::optics
