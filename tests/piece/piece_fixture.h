#pragma once
// A fresh piece folder whose mirror "scan" is the press's predicted dome, so
// the sculpt and fab steps can run without the press and scan steps.
#include <filesystem>
#include <string>

#include "anamorph/mesh/io.h"
#include "anamorph/piece/new_piece.h"
#include "anamorph/press/dome_mesh.h"
#include "test_support.h"

namespace anamorph::piece::testing {

inline std::filesystem::path FreshFolder(const std::string& name) {
  return test_support::AbsentOutputDir("piece", name);
}

inline PieceLayout PieceWithDomeMirror(const std::string& name) {
  const PieceLayout piece = CreatePiece(FreshFolder(name));
  mesh::SaveMesh(piece.scan() / "mirror.ply", press::MakeDomeMesh(500, 120));
  return piece;
}

}  // namespace anamorph::piece::testing
