#pragma once
// A fresh piece folder whose mirror "scan" is the press's predicted dome, so
// the sculpt and fab steps can run without the press and scan steps.
#include <filesystem>
#include <string>

#include "anamorph/mesh/io.h"
#include "anamorph/piece/new_piece.h"
#include "anamorph/press/dome_mesh.h"

namespace anamorph::piece::testing {

inline std::filesystem::path FreshFolder(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("anamorph_piece_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

inline PieceLayout PieceWithDomeMirror(const std::string& name) {
  const PieceLayout piece = CreatePiece(FreshFolder(name));
  mesh::SaveMesh(piece.scan() / "mirror.ply", press::MakeDomeMesh(500, 120));
  return piece;
}

}  // namespace anamorph::piece::testing
