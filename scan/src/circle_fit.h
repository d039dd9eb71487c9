#pragma once
// Internal: circles fitted to 2-D points (the rim of a mirror, the clamp
// ring), in the plane of the fixture.
#include <Eigen/Core>
#include <vector>

namespace anamorph::scan::internal {

// Geometric least-squares circle (Gauss-Newton on |p - c| - r), started at
// *c; *r is set from the mean distance to the start.
void FitCircle(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* c, double* r);

// The rim of a footprint that may be only a sector of a disc (a partial
// scan): the circle through the most `edge` points (within `tol`) among
// circles that hold all but 1 % of `footprint` inside r + tol. The
// containment test is what rejects the straight cut edges of a sector, which
// a huge circle would otherwise fit. Deterministic (fixed seed). False when
// no circle through 3 edge points passes it.
bool BoundaryCircle(const std::vector<Eigen::Vector2d>& edge, const std::vector<Eigen::Vector2d>& footprint, double tol,
                    Eigen::Vector2d* c, double* r);

}  // namespace anamorph::scan::internal
