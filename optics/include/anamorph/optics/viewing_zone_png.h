#pragma once
// The viewing zone as a heat map for a person: one panel per depth slice
// (nearest the optics on the right), each a grid of horizontal x vertical
// cells coloured by the median error of that eye position on the scale of
// error.png (green 0 px, yellow 1 px, red >= 3 px; grey: nothing to compare,
// or the eye inside an optic), the design eye outlined, with a legend.
#include <filesystem>

#include <Eigen/Core>

#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {

// The picture's size in pixels (width, height) for a grid of these counts.
Eigen::Vector2i ViewingZonePngSize(const Eigen::Vector3i& points);

void WriteViewingZonePng(const std::filesystem::path& path, const ViewingZone& zone);

}  // namespace anamorph::optics
