#pragma once
// A new piece has no scanned mirror yet. Until `anamorph scan PIECE` writes
// PIECE/scan/mirror.ply, the piece is designed against the dome its press is
// set to form: the installation `anamorph new` writes names
// PIECE/press/predicted_dome.ply as the mirror's "predicted_mesh", and the
// commands given a piece folder keep that file up to date with
// PIECE/press.json (the same mesh as `anamorph press dome PIECE/press.json`).
// The installation marks the optic as predicted, so no summary and no page
// can pass the prediction off as the scan (docs/piece.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anamorph/optics/installation.h"
#include "anamorph/piece/layout.h"

namespace anamorph::piece {

struct PredictedDome {
  std::filesystem::path mesh;         // PIECE/press/predicted_dome.ply
  double height_mm = 0;               // press.json's target height (after springback)
  double die_diameter_mm = 0;
  double radius_of_curvature_mm = 0;  // of the spherical cap
  // "predicted from press.json: a 120.0 mm dome on the 1000.0 mm die (R = 1101.7 mm)"
  std::string Describe() const;
};

// While PIECE/scan/mirror.ply does not exist: writes the predicted dome from
// PIECE/press.json when it is missing or older than press.json, and returns
// it. Without press.json there is nothing to predict from: a prediction left
// from an earlier press.json is removed (so it is not used as if current)
// and nullopt is returned; so it is once the mirror is scanned (the
// prediction is then left alone). Throws anamorph::Error for an invalid
// press.json.
std::optional<PredictedDome> UpdatePredictedDome(const PieceLayout& piece);

// UpdatePredictedDome, then PIECE/installation.json as read by optics.
optics::Installation LoadPieceInstallation(const PieceLayout& piece);

// "optics[0] (dome) is predicted: ... does not exist yet, ... traced instead"
// for each predicted optic of `installation`; empty when none is.
std::vector<std::string> PredictedOpticsWarnings(const PieceLayout& piece, const optics::Installation& installation);

}  // namespace anamorph::piece
