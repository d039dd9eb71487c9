#include "anamorph/piece/deflect_step.h"

#include <algorithm>

#include "anamorph/deflect/rig.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/optics/installation.h"
#include "anamorph/piece/step_record.h"
#include "stale_warnings.h"

namespace anamorph::piece {

std::vector<std::filesystem::path> DeflectInputs(const PieceLayout& piece) {
  std::vector<std::filesystem::path> files = {piece.rig() / "rig.json"};
  for (const char* folder : {"measure", "reference"}) {
    if (!std::filesystem::is_directory(piece.rig() / folder)) continue;
    std::vector<std::filesystem::path> photos;
    for (const auto& entry : std::filesystem::directory_iterator(piece.rig() / folder)) {
      if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') photos.push_back(entry.path());
    }
    std::sort(photos.begin(), photos.end());
    files.insert(files.end(), photos.begin(), photos.end());
  }
  return files;
}

namespace {

// Whether an optic of the piece's installation traces the measurement once made.
bool TracedOnceMeasured(const PieceLayout& piece) {
  const optics::Installation inst = optics::LoadInstallation(piece.installation());
  for (const optics::ElementSpec& e : inst.optics) {
    if (!e.measured_mesh.empty() &&
        std::filesystem::weakly_canonical(e.measured_mesh) == std::filesystem::weakly_canonical(piece.measured_mirror()))
      return true;
  }
  return false;
}

}  // namespace

deflect::DecodeResult RunDeflectStep(const PieceLayout& piece, deflect::DecodeOptions options, const StepProgress& progress) {
  if (!std::filesystem::exists(piece.scanned_mirror())) {
    throw Error(piece.scanned_mirror().string() + " does not exist: deflectometry corrects the scanned mirror, so scan it "
                "first (`anamorph scan " + piece.root().string() + "`)");
  }
  if (!std::filesystem::exists(piece.rig() / "rig.json")) {
    throw Error((piece.rig() / "rig.json").string() + " does not exist: put the deflectometry rig's rig.json and its photos "
                "(measure/, reference/) in " + piece.rig().string() + " (docs/deflect.md, \"Setting up a real monitor and "
                "camera\"), or simulate one with `anamorph deflect simulate MIRROR.ply --out " + piece.rig().string() + "`");
  }
  if (progress) {
    for (const std::string& w : internal::StaleUpstreamWarnings(piece, "deflect")) progress("warning: " + w);
  }
  std::vector<std::filesystem::path> inputs = DeflectInputs(piece);
  inputs.insert(inputs.begin(), piece.scanned_mirror());
  StepRecord record = MakeStepRecord(piece, "deflect", inputs);

  options.progress = progress;
  const deflect::DecodeResult result = deflect::Decode(piece.rig(), mesh::LoadMesh(piece.scanned_mirror()), options);
  deflect::WriteDecode(piece.deflect(), result, deflect::LoadRig(piece.rig() / "rig.json"));
  record.options = {{"grid_mm", options.grid_mm}, {"max_iterations", options.max_iterations},
                    {"min_modulation", options.phase.min_modulation}};
  record.results = {{"coverage", result.coverage}, {"slope_rms_urad", result.slope_rms_urad},
                    {"height_rms_um", result.height_rms_um}, {"confidence_median", result.confidence_median},
                    {"iterations", result.iterations}};
  if (!TracedOnceMeasured(piece)) {
    record.warnings.push_back("no optic of installation.json names \"measured_mesh\": \"deflect/mirror.ply\", so sculpt "
                              "keeps tracing the scan; add that key to the mirror's entry (docs/installation.md)");
  }
  if (result.coverage < 0.9) {
    record.warnings.push_back("the fringes covered " + std::to_string(static_cast<int>(100 * result.coverage)) +
                              " % of the mirror; elsewhere mirror.ply keeps the scan's normals");
  }
  if (progress) {
    for (const std::string& w : record.warnings) progress("warning: " + w);
  }
  WriteStepRecord(piece.deflect(), record);
  return result;
}

}  // namespace anamorph::piece
