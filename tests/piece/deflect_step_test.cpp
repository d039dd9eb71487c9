// The deflect step on a piece whose mirror is a concave 1000 mm dome with a
// polishing ripple (0.1 mm, 150 mm wavelength) and a 5 um dent, scanned as
// the smooth sphere (a scan through matte spray cannot see the ripple). The
// rig is simulated from the polished mirror and calibrated from its own
// photos. The sculpture made for the
// measured mirror must be right in the mirror as polished; the one made for
// the scan is not.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/verify_through_optics.h"
#include "anamorph/piece/deflect_step.h"
#include "anamorph/piece/predicted_dome.h"
#include "anamorph/piece/report.h"
#include "anamorph/piece/sculpt_step.h"
#include "anamorph/piece/status.h"
#include "anamorph/piece/step_record.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

// The dome hung on a wall, its polished (+Z) side toward the viewer, and a
// sculpture seen inside it (as examples/dome, on the measured mesh).
const char* const kInstallation = R"({
  "viewer": { "eye": [0, -2500, 0], "look_at": [0, 0, 0], "fov_deg": 14 },
  "sculpture": {
    "shape": { "type": "torus_knot", "p": 2, "q": 5, "radius": 110, "tube_radius": 28, "segments": 600, "sides": 24 },
    "transform": { "translate": [260, 400, 200], "rotate_deg": [90, 0, 0] }
  },
  "optics": [
    { "name": "dome", "material": "mirror", "mesh": "scan/mirror.ply", "measured_mesh": "deflect/mirror.ply",
      "transform": { "rotate_deg": [90, 0, 0] } }
  ],
  "deformation": { "delta": 0.8, "mu": 1.0, "max_bounces": 4, "smoothing": true, "unmapped": "keep" },
  "render": { "width": 384, "height": 384 },
  "viewing_zone": { "enabled": false }
})";

deflect::DomeOptions PolishedDome() {
  deflect::DomeOptions o;
  o.ripple_amplitude_mm = 0.1;
  o.ripple_wavelength_mm = 150;
  o.ripple_angle_deg = 30;  // not along an axis of the view
  o.dent_depth_mm = 0.005;
  return o;
}

const StepStatus& StatusOf(const std::vector<StepStatus>& all, const std::string& step) {
  for (const StepStatus& s : all) {
    if (s.step == step) return s;
  }
  throw Error("no step " + step);
}

// The installation's optics with the dome replaced by the mirror as polished.
std::vector<optics::OpticalElement> ThroughPolishedMirror(optics::Installation inst, const std::filesystem::path& polished) {
  inst.optics.at(0).mesh = polished;
  inst.optics.at(0).measured = false;
  return optics::BuildOpticalElements(inst);
}

TEST(DeflectStep, TheSculptureMadeForTheMeasuredMirrorIsRightInThePolishedOne) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder("deflect_step"));
  { std::ofstream(piece.installation()) << kInstallation; }
  mesh::SaveMesh(piece.scanned_mirror(), deflect::MakeDome(deflect::DomeOptions{}));
  const std::filesystem::path polished = piece.root() / "polished_mirror.ply";
  mesh::SaveMesh(polished, deflect::MakeDome(PolishedDome()));

  // Without a rig the step says what to put where, and writes nothing.
  try {
    RunDeflectStep(piece, {});
    FAIL() << "a piece without a rig was measured";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rig.json"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(piece.measured_mirror()));
  EXPECT_FALSE(std::filesystem::exists(piece.deflect() / "step.json"));

  // A sculpt on the scan, before the measurement exists.
  optics::SculptOptions quick;
  quick.width = quick.height = 64;
  quick.quiet = true;
  RunSculptStep(piece, quick);

  deflect::SimulateOptions rig;
  rig.seed = 11;  // not the simulator's default noise
  deflect::Simulate(deflect::MakeDome(PolishedDome()), piece.rig(), rig);
  // As a user would: the rig calibrated from its own photos, not the simulator's truth.
  deflect::SaveRig(piece.rig() / "rig.json", deflect::Calibrate(piece.rig(), {}));
  const deflect::DecodeResult measured = RunDeflectStep(piece, {});
  EXPECT_GE(measured.coverage, 0.9);
  ASSERT_TRUE(std::filesystem::exists(piece.measured_mirror()));
  ASSERT_TRUE(std::filesystem::exists(piece.deflect() / "step.json"));
  EXPECT_TRUE(ReadStepRecord(piece.deflect())->warnings.empty());  // the dome names the measurement, and it covers it

  // The sculpt that ran on the scan is stale now, and says why.
  const std::vector<StepStatus> status = PieceStatus(piece);
  EXPECT_EQ(StatusOf(status, "deflect").state, StepState::kUpToDate);
  const StepStatus& sculpt = StatusOf(status, "sculpt");
  ASSERT_EQ(sculpt.state, StepState::kStale);
  ASSERT_FALSE(sculpt.reasons.empty());
  EXPECT_NE(sculpt.reasons.front().find("deflect/mirror.ply exists now"), std::string::npos) << sculpt.reasons.front();

  // Sculpted against the measurement, seen in the mirror as polished.
  optics::SculptOptions options;
  options.quiet = true;
  const optics::Installation inst = LoadPieceInstallation(piece);
  ASSERT_TRUE(inst.optics.at(0).measured);
  const optics::SculptResult on_measured = optics::ComputeSculpt(inst, options);
  const optics::VerificationStats measured_seen = optics::VerifyThroughOptics(on_measured, ThroughPolishedMirror(inst, polished));

  // Sculpted against the scan, seen in the same mirror.
  optics::Installation scan_only = inst;
  scan_only.optics.at(0).measured = false;
  const optics::SculptResult on_scan = optics::ComputeSculpt(scan_only, options);
  const optics::VerificationStats scan_seen = optics::VerifyThroughOptics(on_scan, ThroughPolishedMirror(inst, polished));

  std::printf("against the scan: its own median %.3f px, in the polished mirror %.3f px (p95 %.3f, agreement %.4f)\n",
              on_scan.stats.error_px_median, scan_seen.error_px_median, scan_seen.error_px_p95, scan_seen.agreement);
  std::printf("against the measurement: its own median %.3f px, in the polished mirror %.3f px (p95 %.3f, agreement %.4f)\n",
              on_measured.stats.error_px_median, measured_seen.error_px_median, measured_seen.error_px_p95,
              measured_seen.agreement);
  EXPECT_GT(measured_seen.both_pixels, 10000);
  EXPECT_LE(measured_seen.error_px_median, 0.5);
  EXPECT_LE(measured_seen.error_px_p95, 0.25 * scan_seen.error_px_p95);
  EXPECT_GE(scan_seen.error_px_median, 3.0);  // the ripple the scan missed: several pixels
  EXPECT_GT(measured_seen.agreement, 0.7);
  EXPECT_LT(scan_seen.agreement, 0.3);

  // The piece report's section: what was measured, and that sculpt traced it.
  RunSculptStep(piece, quick);
  const std::filesystem::path html = WritePieceReport(piece);
  std::ifstream in(html);
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("<th>the last sculpt traced</th><td>this measurement</td>"), std::string::npos);
  EXPECT_NE(page.find("alt=\"deflect/slope_urad.png\""), std::string::npos);
  EXPECT_NEAR(PieceReportJson(piece)["deflect"]["coverage"].get<double>(), measured.coverage, 1e-9);

  // Touching the scan makes the measurement stale.
  std::filesystem::last_write_time(piece.scanned_mirror(), std::filesystem::file_time_type::clock::now() + std::chrono::seconds(2));
  EXPECT_EQ(StatusOf(PieceStatus(piece), "deflect").state, StepState::kStale);
}

}  // namespace
}  // namespace anamorph::piece
