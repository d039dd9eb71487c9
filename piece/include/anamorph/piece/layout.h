#pragma once
// The conventional files of a piece folder: one piece of art carried from a
// flat sheet to a casting. Every command given a piece folder reads and
// writes these, so the steps run in order without repeating paths
// (docs/piece.md).
//
//   PIECE/installation.json   viewer, sculpture, optics (the mirror is scan/mirror.ply;
//                             press/predicted_dome.ply stands in until it is scanned)
//   PIECE/press.json          press configuration (register map, die, sheet, target height)
//   PIECE/material.json       sheet material (Swift law), updated by `press calibrate`
//   PIECE/scans/              raw scans of the polished mirror (input of `scan`)
//   PIECE/photos/             or photos of it with ArUco markers (input of `scan photos`)
//   PIECE/rig/                a deflectometry rig's rig.json and photos of the polished
//                             mirror (input of `deflect`; its frame is the scan's)
//   PIECE/press/  PIECE/scan/  PIECE/deflect/  PIECE/sculpt/  PIECE/optimize/  PIECE/fab/  PIECE/report/
//                             each step's outputs, with step.json (what it was run with)
#include <filesystem>

namespace anamorph::piece {

class PieceLayout {
 public:
  explicit PieceLayout(std::filesystem::path root) : root_(std::move(root)) {}
  // A piece folder is a folder holding installation.json.
  static bool IsPiece(const std::filesystem::path& path) {
    return std::filesystem::is_directory(path) && std::filesystem::is_regular_file(path / "installation.json");
  }

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path installation() const { return root_ / "installation.json"; }
  std::filesystem::path press_config() const { return root_ / "press.json"; }
  std::filesystem::path material() const { return root_ / "material.json"; }
  std::filesystem::path scans() const { return root_ / "scans"; }
  std::filesystem::path photos() const { return root_ / "photos"; }
  std::filesystem::path rig() const { return root_ / "rig"; }
  std::filesystem::path press() const { return root_ / "press"; }
  std::filesystem::path scan() const { return root_ / "scan"; }
  std::filesystem::path deflect() const { return root_ / "deflect"; }
  std::filesystem::path sculpt() const { return root_ / "sculpt"; }
  std::filesystem::path optimize() const { return root_ / "optimize"; }
  std::filesystem::path fab() const { return root_ / "fab"; }
  std::filesystem::path report() const { return root_ / "report"; }
  // The mirror as scanned (the scan step's output), and the dome predicted
  // from press.json that stands in for it until then.
  std::filesystem::path scanned_mirror() const { return scan() / "mirror.ply"; }
  std::filesystem::path predicted_dome() const { return press() / "predicted_dome.ply"; }
  // The scanned mirror corrected by its measured slopes (the deflect step's output).
  std::filesystem::path measured_mirror() const { return deflect() / "mirror.ply"; }

 private:
  std::filesystem::path root_;
};

}  // namespace anamorph::piece
