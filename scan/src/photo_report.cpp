// The "photos" section of the summary of `anamorph scan photos`: how the
// model got its scale and how far to trust it, and where COLMAP's time went.
#include <nlohmann/json.hpp>

#include "anamorph/mesh/json_eigen.h"
#include "anamorph/scan/photos.h"

namespace anamorph::scan {

std::string PhotoSummaryJson(const PhotoResult& p, const PhotoOptions& o) {
  nlohmann::json j;
  j["images"] = p.images;
  j["images_registered"] = p.images_registered;
  j["points"] = p.cloud.size();
  j["scale"] = {{"source", p.scale_source},
                {"mm_per_unit", p.mm_per_unit},
                {"mm_per_unit_error", p.mm_per_unit_error},
                {"relative_error", p.mm_per_unit > 0 ? p.mm_per_unit_error / p.mm_per_unit : 0.0},
                {"markers_used", p.markers},
                {"marker_side_spread", p.marker_side_spread},
                {"marker_size_mm", o.marker_size_mm},
                {"dictionary", o.dictionary}};
  nlohmann::json markers = nlohmann::json::array();
  for (const PhotoMarker& m : p.marker_list)
    markers.push_back({{"id", m.id},
                       {"views", m.views},
                       {"side_mm", m.side_mm},
                       {"side_residual", m.side_residual},
                       {"reprojection_px", m.reprojection_px},
                       {"centre_mm", ToJson(m.centre_mm)},
                       {"used", m.used}});
  j["markers"] = markers;
  nlohmann::json secs = nlohmann::json::object();
  for (const auto& [step, s] : p.seconds) secs[step] = s;
  j["colmap_seconds"] = secs;
  j["colmap"] = {{"camera_model", o.camera_model},
                 {"camera_params", o.camera_params},
                 {"matcher", o.matcher},
                 {"max_image_size", o.max_image_size},
                 {"max_features", o.max_features},
                 {"max_point_error", o.max_point_error},
                 {"link_spacings", o.link_spacings}};
  return j.dump();
}

}  // namespace anamorph::scan
