#include "viewing_zone_json.h"

#include "anamorph/mesh/error.h"
#include "json_util.h"

namespace anamorph::optics {
namespace {

using nlohmann::json;

json Range(double min, double max) { return json::array({min, max}); }

json Axis(const ViewingZoneGrid& g, int axis) {
  json values = json::array();
  for (int i = 0; i < g.points[axis]; ++i) {
    Eigen::Vector3i index = Eigen::Vector3i::Zero();
    index[axis] = i;
    values.push_back(g.Offset(index.x(), index.y(), index.z())[axis]);
  }
  return values;
}

}  // namespace

json ViewingZoneJson(const ViewingZone& z, const std::string& image) {
  json points = json::array();
  for (const ZonePoint& p : z.points) {
    json j = {{"index", {p.index.x(), p.index.y(), p.index.z()}}, {"offset_mm", ToJson(p.offset_mm)}, {"eye", ToJson(p.eye)},
              {"agreement", p.agreement}, {"error_px_median", p.error_px_median}, {"error_px_p95", p.error_px_p95},
              {"error_px_max", p.error_px_max}, {"intended_pixels", p.intended_pixels},
              {"physical_pixels", p.physical_pixels}, {"both_pixels", p.both_pixels}, {"right", p.Right()}};
    if (!p.inside.empty()) j["inside"] = p.inside;  // not rendered: the eye is inside this optic
    points.push_back(j);
  }
  const ZoneRegion& r = z.region;
  json region = {{"points", r.points}, {"of", z.points.size()}};
  if (r.points > 0) {
    region["horizontal_mm"] = Range(r.min_mm.x(), r.max_mm.x());
    region["vertical_mm"] = Range(r.min_mm.y(), r.max_mm.y());
    region["depth_mm"] = Range(r.min_mm.z(), r.max_mm.z());
  }
  const SweetSpot& s = z.sweet_spot;
  json sweet = nullptr;  // the design eye itself reads wrong: no spot to mark
  if (s.points > 0) {
    sweet = {{"centre_floor_mm", ToJson(s.centre_floor)}, {"size_mm", {s.width_mm, s.depth_mm}},
             {"width_mm", s.width_mm}, {"depth_mm", s.depth_mm},
             {"horizontal_mm", Range(s.horizontal_min_mm, s.horizontal_max_mm)},
             {"depth_along_view_mm", Range(s.depth_min_mm, s.depth_max_mm)},
             {"points", s.points}, {"of", s.of}, {"floor_z_mm", s.floor_z_mm},
             {"floor", s.floor_given ? "viewing_zone.floor_z_mm" : "the lowest point of the optics and the deformed sculpture"}};
  }
  return {{"enabled", true},
          {"width", z.width},
          {"height", z.height},
          {"criterion", "right: both views see the sculpture and error_px_median <= " + Str(kZoneRightMedianPx)},
          {"frame", {{"right", ToJson(z.right)}, {"up", ToJson(z.up)}, {"forward", ToJson(z.forward)}}},
          {"half_extent_mm", ToJson(z.grid.half_extent_mm)},
          {"points_per_axis", {z.grid.points.x(), z.grid.points.y(), z.grid.points.z()}},
          {"axes_mm", {{"horizontal", Axis(z.grid, 0)}, {"vertical", Axis(z.grid, 1)}, {"depth", Axis(z.grid, 2)}}},
          {"points", points},
          {"region", region},
          {"sweet_spot", sweet},
          {"image", image},
          {"time_s", z.seconds}};
}

}  // namespace anamorph::optics
