// The demo's deflectometry step on a piece whose scan is a dome predicted
// from the press: the polishing ripple it adds is measured where the
// sculpture is seen, and the sculpture made for the measurement is right in
// the polished mirror where the one made for the scan is not.
#include "demo_deflect.h"

#include <gtest/gtest.h>

#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

TEST(DemoDeflect, TheMeasuredMirrorMendsWhatTheScanMissed) {
  const PieceLayout piece = testing::PieceWithDomeMirror("demo_deflect");
  internal::PolishOptions polish;
  polish.ripple_angle_deg = 55;  // not the demo's
  polish.seed = 23;
  const nlohmann::json r = internal::MeasurePolishedMirror(piece, polish, {});
  const nlohmann::json& scan = r["sculpted_for_the_scan"];
  const nlohmann::json& measured = r["sculpted_for_the_measurement"];
  // A convex dome shrinks the image of the sculpture near it, and with it
  // the error of the ripple: a fraction of a pixel here, yet 10 times what
  // remains after the measurement.
  EXPECT_GE(scan["error_px_median"].get<double>(), 0.2);
  EXPECT_LE(measured["error_px_median"].get<double>(), 0.1 * scan["error_px_median"].get<double>());
  EXPECT_LE(measured["error_px_p95"].get<double>(), 0.1 * scan["error_px_p95"].get<double>());
  EXPECT_GE(r["coverage"].get<double>(), 0.2);  // the part of the mirror the rig saw, around where the sculpture is seen
  EXPECT_TRUE(std::filesystem::exists(piece.measured_mirror()));
  EXPECT_TRUE(std::filesystem::exists(piece.root() / "demo" / "error_in_polished_mirror_measured.png"));
}

}  // namespace
}  // namespace anamorph::piece
