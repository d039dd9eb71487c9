// The studio on a piece straight from `anamorph new`: the dome predicted from
// press.json stands in for the mirror (said in the state and every preview),
// Save keeps the installation naming the scan, and a mirror scanned while
// the studio is open replaces the prediction at the next request.
#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/optics/installation.h"
#include "anamorph/piece/new_piece.h"
#include "anamorph/press/dome_mesh.h"
#include "studio_fixture.h"

namespace anamorph::studio::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path NewPiece(const std::string& test) {
  const fs::path dir = fs::path(ANAMORPH_BINARY_DIR) / "test_out" / "studio" / test / "fresh";
  fs::remove_all(dir.parent_path());
  fs::create_directories(dir.parent_path());
  return piece::CreatePiece(dir).root();
}

TEST_F(StudioTest, NewPiecePreviewsThePredictedDomeUntilTheMirrorIsScanned) {
  StartStudioOn(NewPiece("NewPiecePreviewsThePredictedDome"));
  const auto state = client_->Get(Api("/state").c_str());
  ASSERT_EQ(state->status, 200) << state->body;
  const json optic = Json(state)["optics"][0];
  EXPECT_EQ(optic["predicted"], true);
  EXPECT_EQ(optic["mesh"], "scan/mirror.ply");
  EXPECT_EQ(optic["traced"], "press/predicted_dome.ply");
  EXPECT_EQ(optic["source"], "PREDICTED, not scanned: scan/mirror.ply does not exist yet; predicted from press.json: a "
                             "120 mm dome on the 1000 mm die (R = 1101.7 mm) is traced instead");

  const auto first = Post(Api("/preview"), "{}");
  ASSERT_EQ(first->status, 200) << first->body;
  const json a = Json(first);
  EXPECT_EQ(a["total"].get<int>(), 600 * 32);  // the torus knot of `anamorph new`
  EXPECT_GT(a["mapped"].get<int>(), 0) << "the sculpture is seen in the predicted dome";
  EXPECT_EQ(a["optics"][0]["predicted"], true);
  const std::string predicted_mesh = client_->Get(Api("/mesh/optic-0").c_str())->body;

  // Save writes the installation as it names the mirror: the scan, with the prediction as its stand-in.
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  const optics::Installation saved = optics::LoadInstallation(piece_ / "installation.json");
  EXPECT_EQ(saved.optics[0].mesh, piece_ / "scan/mirror.ply");
  EXPECT_EQ(saved.optics[0].predicted_mesh, piece_ / "press/predicted_dome.ply");
  EXPECT_TRUE(saved.optics[0].predicted);

  // The mirror is scanned (here: a lower dome) while the studio is open.
  mesh::SaveMesh(piece_ / "scan/mirror.ply", press::MakeDomeMesh(500, 90));
  const auto second = Post(Api("/preview"), "{}");
  ASSERT_EQ(second->status, 200) << second->body;
  const json b = Json(second);
  EXPECT_EQ(b["optics"][0]["predicted"], false);
  EXPECT_EQ(b["optics"][0]["traced"], "scan/mirror.ply");
  EXPECT_EQ(b["optics"][0]["source"], "mesh scan/mirror.ply");
  EXPECT_NE(b["box"]["size_mm"], a["box"]["size_mm"]) << "the flatter mirror deforms the sculpture differently";
  const std::string scanned_mesh = client_->Get(Api("/mesh/optic-0").c_str())->body;
  EXPECT_EQ(scanned_mesh.size(), predicted_mesh.size());  // the same dome tessellation ...
  EXPECT_NE(scanned_mesh, predicted_mesh);                // ... at another height
  EXPECT_EQ(Json(client_->Get(Api("/state").c_str()))["optics"][0]["predicted"], false);

  // The polished mirror is measured by deflectometry: its measurement is traced from then on.
  mesh::SaveMesh(piece_ / "deflect/mirror.ply", press::MakeDomeMesh(500, 95));
  const auto third = Post(Api("/preview"), "{}");
  ASSERT_EQ(third->status, 200) << third->body;
  const json c = Json(third);
  EXPECT_EQ(c["optics"][0]["measured"], true);
  EXPECT_EQ(c["optics"][0]["traced"], "deflect/mirror.ply");
  EXPECT_EQ(c["optics"][0]["source"].get<std::string>().rfind("MEASURED by deflectometry: deflect/mirror.ply", 0), 0u)
      << c["optics"][0]["source"];
  EXPECT_NE(client_->Get(Api("/mesh/optic-0").c_str())->body, scanned_mesh);
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  EXPECT_EQ(optics::LoadInstallation(piece_ / "installation.json").optics[0].measured_mesh, piece_ / "deflect/mirror.ply");
}

TEST_F(StudioTest, NewPieceWithoutPressJsonOrScanIsRefusedNamingBoth) {
  const fs::path piece = NewPiece("NewPieceWithoutPressJsonOrScan");
  fs::remove(piece / "press.json");
  try {
    StartStudioOn(piece);
    FAIL() << "the studio opened a piece with neither a scan nor press.json";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\"scan/mirror.ply\": file"), std::string::npos) << what;
    EXPECT_NE(what.find("press/predicted_dome.ply"), std::string::npos) << what;
    EXPECT_NE(what.find("restore press.json"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace anamorph::studio::testing
