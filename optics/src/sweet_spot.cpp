// The region of the viewing zone where the sculpture reads right, and its
// footprint on the floor (the sweet spot the artist marks).
#include <algorithm>
#include <vector>

#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {
namespace {

// The points reached from the centre through right neighbours (one step
// along one axis at a time), restricted to `allowed`; empty when the centre
// is not right.
std::vector<int> ConnectedFromCentre(const ViewingZone& zone, const std::vector<bool>& allowed) {
  const Eigen::Vector3i n = zone.grid.points;
  const auto flat = [&](const Eigen::Vector3i& q) { return q.x() + n.x() * (q.y() + n.y() * q.z()); };
  const int centre = flat(n / 2);
  std::vector<int> found;
  if (!allowed[centre] || !zone.points[centre].Right()) return found;
  std::vector<bool> seen(zone.points.size(), false);
  std::vector<int> stack = {centre};
  seen[centre] = true;
  while (!stack.empty()) {
    const int at = stack.back();
    stack.pop_back();
    found.push_back(at);
    for (int axis = 0; axis < 3; ++axis) {
      for (int step : {-1, 1}) {
        Eigen::Vector3i q = zone.points[at].index;
        q[axis] += step;
        if (q[axis] < 0 || q[axis] >= n[axis]) continue;
        const int next = flat(q);
        if (seen[next] || !allowed[next] || !zone.points[next].Right()) continue;
        seen[next] = true;
        stack.push_back(next);
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

ZoneRegion RegionOf(const ViewingZone& zone, const std::vector<int>& members) {
  ZoneRegion r;
  r.points = static_cast<int>(members.size());
  if (members.empty()) return r;
  r.min_mm = r.max_mm = zone.points[members.front()].offset_mm;
  for (int m : members) {
    r.min_mm = r.min_mm.cwiseMin(zone.points[m].offset_mm);
    r.max_mm = r.max_mm.cwiseMax(zone.points[m].offset_mm);
  }
  return r;
}

// How long a span along `axis` (a unit vector) is on the floor (+Z up).
double FloorLength(const Eigen::Vector3d& axis, double span) { return span * Eigen::Vector2d(axis.x(), axis.y()).norm(); }

}  // namespace

ZoneRegion FindZoneRegion(const ViewingZone& zone) {
  return RegionOf(zone, ConnectedFromCentre(zone, std::vector<bool>(zone.points.size(), true)));
}

SweetSpot FindSweetSpot(const ViewingZone& zone, double floor_z_mm) {
  // The design eye height is the middle vertical slice: only its points may join.
  const int middle = zone.grid.points.y() / 2;
  std::vector<bool> slice(zone.points.size());
  for (size_t p = 0; p < zone.points.size(); ++p) slice[p] = zone.points[p].index.y() == middle;
  const ZoneRegion r = RegionOf(zone, ConnectedFromCentre(zone, slice));
  SweetSpot s;
  s.floor_z_mm = floor_z_mm;
  s.points = r.points;
  s.of = zone.grid.points.x() * zone.grid.points.z();
  if (r.points == 0) return s;
  s.horizontal_min_mm = r.min_mm.x();
  s.horizontal_max_mm = r.max_mm.x();
  s.depth_min_mm = r.min_mm.z();
  s.depth_max_mm = r.max_mm.z();
  s.width_mm = FloorLength(zone.right, s.horizontal_max_mm - s.horizontal_min_mm);
  s.depth_mm = FloorLength(zone.forward, s.depth_max_mm - s.depth_min_mm);
  const Eigen::Vector3d centre = zone.Centre().eye + 0.5 * (s.horizontal_min_mm + s.horizontal_max_mm) * zone.right +
                                 0.5 * (s.depth_min_mm + s.depth_max_mm) * zone.forward;
  s.centre_floor = Eigen::Vector3d(centre.x(), centre.y(), floor_z_mm);
  return s;
}

}  // namespace anamorph::optics
