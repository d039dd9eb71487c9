#pragma once
// The result of `anamorph scan` against the ground truth of a simulated scene:
// height and normal errors of the fitted model over the central share of the
// true aperture (by area), sampled on a sunflower pattern of the truth.
#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/simulate.h"

namespace anamorph::scan {

struct SceneError {
  double height_rms_mm = 0;     // model height minus true height, along the model's axis
  double normal_mean_deg = 0;   // mean angle between model and true normals
  double normal_max_deg = 0;
  double coverage = 0;          // share of the evaluated region inside the model's aperture
  int samples = 0;              // evaluated points inside the model's aperture
};

// area_share: the central part of the true (round) aperture evaluated, e.g.
// 0.95 = the disk of radius sqrt(0.95) times the aperture radius.
SceneError CompareToScene(const SimulatedScans& sim, const ScanResult& result, double area_share = 0.95,
                          int samples = 20000);

}  // namespace anamorph::scan
