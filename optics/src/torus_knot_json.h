#pragma once
// installation.json's generated sculpture, {"type": "torus_knot", "p": ..}:
// the keys are the fields of mesh::TorusKnotOptions (read and written here).
#include <nlohmann/json.hpp>

#include "anamorph/mesh/primitives.h"

namespace anamorph::mesh {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TorusKnotOptions, p, q, radius, tube_radius, segments, sides)

}  // namespace anamorph::mesh
