#pragma once
#include <string>

namespace anamorph::optics {

enum class Material { kMirror, kDielectric };

inline const char* ToString(Material m) { return m == Material::kMirror ? "mirror" : "dielectric"; }

}  // namespace anamorph::optics
