#pragma once
// The "viewing_zone" entry of sculpt's summary.json.
#include <nlohmann/json.hpp>

#include "anamorph/optics/viewing_zone.h"

namespace anamorph::optics {

// `image`: the heat map's file name in the output folder.
nlohmann::json ViewingZoneJson(const ViewingZone& zone, const std::string& image);

}  // namespace anamorph::optics
