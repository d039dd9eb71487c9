#pragma once
// Base64 (RFC 4648) for images embedded in the report page.
#include <string>

namespace anamorph::piece {

std::string Base64(const std::string& bytes);

}  // namespace anamorph::piece
