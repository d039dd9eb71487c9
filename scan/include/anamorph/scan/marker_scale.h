#pragma once
// The model's metric scale from ArUco markers of known size
// (src/marker_scale.cpp).
#include <filesystem>
#include <vector>

#include "anamorph/scan/marker_corners.h"
#include "anamorph/scan/photos.h"

namespace anamorph::scan {

struct MarkerScale {
  double mm_per_unit = 0, mm_per_unit_error = 0;
  double side_spread = 0;  // relative std of the sides of the markers used
  int used = 0;
  std::vector<PhotoMarker> markers;  // every marker triangulated, used or not
};

// The scale from marker sightings, found[i] in model.images[i]: each corner
// seen in two or more images is triangulated with the model's cameras (least
// squares in the image, observations more than 2 px off dropped), each
// marker's side is the mean of its four (from the midline square, divided by
// side_fraction), and markers whose scale is far from the median (3.5 robust
// sigmas, at least 0.2 %) are rejected. mm_per_unit is the mean over the
// markers used, mm_per_unit_error its standard error. Throws anamorph::Error,
// saying what to do, when fewer than options.min_markers markers remain.
MarkerScale ScaleFromSightings(const ColmapModel& model, const std::vector<MarkerImage>& found,
                               const PhotoOptions& options, const std::string& where);

// FindMarkers in every registered image of `images`, then ScaleFromSightings.
MarkerScale ScaleFromMarkers(const ColmapModel& model, const std::filesystem::path& images, const PhotoOptions& options);

}  // namespace anamorph::scan
