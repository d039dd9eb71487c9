#pragma once
// `anamorph new NAME`: a piece folder with a documented installation file,
// press configuration and material file, and a sub-folder per step.
#include <filesystem>

#include "anamorph/piece/layout.h"

namespace anamorph::piece {

// Creates `root` (which must not exist yet, or be an empty folder). Throws
// anamorph::Error naming the folder otherwise; nothing is written then.
PieceLayout CreatePiece(const std::filesystem::path& root);

}  // namespace anamorph::piece
