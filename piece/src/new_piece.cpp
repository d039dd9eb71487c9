#include "anamorph/piece/new_piece.h"

#include <nlohmann/json.hpp>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/piece/predicted_dome.h"
#include "anamorph/press/material.h"
#include "anamorph/press/press_config.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

// The mirror is the one the scan step makes, in its own frame (+Z out of the
// polished side), hung on a wall facing the viewer.
const char* const kInstallation = R"(// The installation of this piece (docs/installation.md lists every key).
// Millimetres; +Z is up; the viewer looks along +Y at a mirror on the wall.
{
  // Where the one eye is that sees the sculpture right, and what it looks at.
  "viewer": { "eye": [0, -1800, 100], "look_at": [0, 0, 0], "fov_deg": 34 },
  // The sculpture as it should look in the mirror (the "target"). Replace
  // "shape" by "mesh": "my_sculpture.ply" (relative to this file) for your own.
  "sculpture": {
    "shape": { "type": "torus_knot", "p": 2, "q": 3, "radius": 90, "tube_radius": 25, "segments": 600, "sides": 32 },
    "transform": { "translate": [60, 380, 40], "rotate_deg": [80, 0, 15] }
  },
  // The polished dome as scanned: `anamorph scan PIECE` writes scan/mirror.ply
  // in the mirror's own frame (+Z out of the polished side). Until then the
  // dome predicted from press.json stands in for it (press/predicted_dome.ply,
  // kept up to date by the commands given this folder), marked as predicted
  // in every summary and in the studio. Once `anamorph deflect PIECE` has
  // measured the polished mirror's slopes, deflect/mirror.ply (the scan
  // corrected by them) is traced instead. 90 degrees about X turns the polished
  // side toward the viewer, 30 about Z sends the reflected rays off to the
  // side, so the deformed sculpture stands out of the line of sight.
  "optics": [
    { "name": "dome", "material": "mirror", "mesh": "scan/mirror.ply", "predicted_mesh": "press/predicted_dome.ply",
      "measured_mesh": "deflect/mirror.ply", "transform": { "rotate_deg": [90, 0, 30] } }
  ],
  // delta: distance of the deformed sculpture from the mirror, in sculpture
  // diagonals ("auto": where the target is); mu: how much depth it keeps.
  "deformation": { "delta": "auto", "mu": 1.0, "max_bounces": 4, "smoothing": true, "unmapped": "keep" },
  "render": { "width": 384, "height": 384 },
  // What `anamorph optimize PIECE` may change, and the room it must fit in.
  "optimize": {
    "delta": [0.3, 3.0],
    "mu": [0.6, 1.4],
    "viewer": { "translate_mm": [100, 0, 100] },
    "sculpture": { "translate_mm": 60, "rotate_deg": 10 },
    "workspace": { "min": [-1500, -1700, -1200], "max": [1500, 0, 1500] },
    "max_size_mm": 1500,
    "budget": 60,
    "seed": 1
  }
}
)";

}  // namespace

PieceLayout CreatePiece(const fs::path& root) {
  if (fs::exists(root) && !(fs::is_directory(root) && fs::is_empty(root))) {
    throw Error("'" + root.string() + "' already exists and is not an empty folder; choose a new name for the piece");
  }
  const PieceLayout piece(root);
  fs::create_directories(root);
  try {
    WriteTextAtomically(piece.installation(), kInstallation);
    nlohmann::json press = nlohmann::json::parse(press::DefaultPressConfigJson());
    press["comment"] = "The press of this piece (docs/press.md lists every key): register map of the PLC, the serial "
                       "height gauge, die and sheet, target dome height after springback, control and safety limits. "
                       "`anamorph press run PIECE` forms the dome; point modbus.url and gauge.device at the real press.";
    press["sheet"]["material"] = "material.json";
    WriteTextAtomically(piece.press_config(), press.dump(2) + "\n");
    nlohmann::json material = nlohmann::json::parse(press::MaterialToJson(press::Stainless304()));
    material["comment"] = "Sheet material, Swift hardening law sigma = K (eps0 + eps)^n. `anamorph press calibrate "
                          "PIECE/press/run.csv --out PIECE/material.json` refits it from a run of this press.";
    WriteTextAtomically(piece.material(), material.dump(2) + "\n");
    for (const fs::path& dir : {piece.scans(), piece.press(), piece.scan(), piece.rig(), piece.deflect(), piece.sculpt(),
                                piece.optimize(), piece.fab(), piece.report()}) {
      fs::create_directories(dir);
    }
    WriteTextAtomically(piece.scans() / "README.txt",
                        "Put the raw scans of the polished mirror here (PLY, PCD, OBJ, STL, XYZ/CSV), several partial "
                        "views welcome, then run `anamorph scan PIECE`.\n");
    WriteTextAtomically(piece.rig() / "README.txt",
                        "Optional, after polishing: a deflectometry rig's rig.json and its photos of the polished mirror "
                        "(measure/, reference/, charuco/; docs/deflect.md), then run `anamorph deflect PIECE`; sculpt then "
                        "traces deflect/mirror.ply, the scan corrected by the measured slopes.\n");
    UpdatePredictedDome(piece);  // the mirror until it is scanned
  } catch (...) {
    std::error_code ec;
    fs::remove_all(root, ec);  // nothing half-made is left
    throw;
  }
  return piece;
}

}  // namespace anamorph::piece
