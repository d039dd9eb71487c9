#pragma once
// Internal: RANSAC for one plane, through PCL's sample consensus, the one part
// of PCL the scan library links. (SACSegmentation would pull in PCL's
// segmentation, features and filters libraries, whose 190 000 symbols every
// program that links the scan library binds at start-up, 0.1 s per run.)
#include <vector>

#include "anamorph/scan/point_cloud.h"

namespace anamorph::scan::internal {

struct PlaneFit {
  double a = 0, b = 0, c = 0, d = 0;  // a x + b y + c z + d = 0, (a, b, c) of unit length
  std::vector<int> inliers;           // rows of P within the threshold
};

// P: #P x 3, centred by the caller (PCL works in float). Exactly what PCL's
// SACSegmentation does for SACMODEL_PLANE with SAC_RANSAC (its fixed seed, a
// probability of 0.99): the best of at most max_iterations hypotheses and,
// with refine, its least-squares refit and the inliers of that. False when
// no plane was found.
bool FitPlaneRansac(const Points& P, double threshold, int max_iterations, bool refine, PlaneFit* out);

}  // namespace anamorph::scan::internal
