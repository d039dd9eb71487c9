#include "anamorph/piece/predicted_dome.h"

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/press/bulge_model.h"
#include "anamorph/press/dome_mesh.h"
#include "anamorph/press/press_config.h"

namespace anamorph::piece {

namespace fs = std::filesystem;

std::string PredictedDome::Describe() const {
  return "predicted from press.json: a " + Millimetres(height_mm) + " dome on the " + Millimetres(die_diameter_mm) +
         " die (R = " + Millimetres(radius_of_curvature_mm) + ")";
}

std::optional<PredictedDome> UpdatePredictedDome(const PieceLayout& piece) {
  if (fs::exists(piece.scanned_mirror())) return std::nullopt;
  if (!fs::exists(piece.press_config())) {
    std::error_code ignored;
    fs::remove(piece.predicted_dome(), ignored);
    return std::nullopt;
  }
  const press::PressConfig config = press::LoadPressConfig(piece.press_config());
  PredictedDome dome;
  dome.mesh = piece.predicted_dome();
  dome.height_mm = config.target_height_mm;
  dome.die_diameter_mm = config.die_diameter_mm;
  const double die_radius = config.sheet().die_radius_mm;
  dome.radius_of_curvature_mm = press::DomeRadius(die_radius, dome.height_mm);
  // Like make: rewritten when press.json is newer than the prediction.
  if (!fs::exists(dome.mesh) || fs::last_write_time(dome.mesh) < fs::last_write_time(piece.press_config())) {
    fs::create_directories(piece.press());
    mesh::SaveMesh(dome.mesh, press::MakeDomeMesh(die_radius, dome.height_mm));
  }
  return dome;
}

optics::Installation LoadPieceInstallation(const PieceLayout& piece) {
  UpdatePredictedDome(piece);
  return optics::LoadInstallation(piece.installation());
}

std::vector<std::string> PredictedOpticsWarnings(const PieceLayout& piece, const optics::Installation& installation) {
  std::vector<std::string> warnings;
  for (size_t i = 0; i < installation.optics.size(); ++i) {
    const optics::ElementSpec& e = installation.optics[i];
    if (!e.predicted) continue;
    warnings.push_back("optics[" + std::to_string(i) + "] (" + e.name + ") is predicted, not measured: " +
                       PathInPiece(piece, e.mesh) + " does not exist yet, so " + PathInPiece(piece, e.predicted_mesh) +
                       " stands in for it; scan the mirror (`anamorph scan " + piece.root().string() +
                       "`) and run this step again before fabricating");
  }
  return warnings;
}

}  // namespace anamorph::piece
