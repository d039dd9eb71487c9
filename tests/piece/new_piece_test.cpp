// `anamorph new`: the piece folder and its documented files.
#include "anamorph/piece/new_piece.h"

#include <gtest/gtest.h>

#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/installation.h"
#include "anamorph/press/material.h"
#include "anamorph/press/press_config.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

TEST(NewPiece, WritesFilesTheStepsRead) {
  const PieceLayout piece = CreatePiece(testing::FreshFolder("new"));
  EXPECT_TRUE(PieceLayout::IsPiece(piece.root()));
  for (const fs::path& dir : {piece.scans(), piece.press(), piece.scan(), piece.rig(), piece.deflect(), piece.sculpt(),
                              piece.optimize(), piece.fab(), piece.report()}) {
    EXPECT_TRUE(fs::is_directory(dir)) << dir;
  }
  const press::PressConfig press = press::LoadPressConfig(piece.press_config());
  EXPECT_DOUBLE_EQ(press.die_diameter_mm, 1000.0);
  EXPECT_DOUBLE_EQ(press.material.k_mpa, press::LoadMaterial(piece.material()).k_mpa);
  // The installation is documented by comments, and names the mirror the scan step will write.
  std::ifstream in(piece.installation());
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("// "), std::string::npos);
  // Not scanned yet: the dome predicted from press.json stands in for scan/mirror.ply, marked as predicted.
  EXPECT_TRUE(fs::is_regular_file(piece.predicted_dome()));
  const optics::Installation fresh = optics::LoadInstallation(piece.installation());
  ASSERT_EQ(fresh.optics.size(), 1u);
  EXPECT_TRUE(fresh.optics[0].predicted);
  EXPECT_EQ(fresh.optics[0].mesh, piece.scanned_mirror());
  EXPECT_EQ(fresh.optics[0].TracedMesh(), piece.predicted_dome());
  const PieceLayout with_mirror = testing::PieceWithDomeMirror("new_with_mirror");
  EXPECT_FALSE(optics::LoadInstallation(with_mirror.installation()).optics[0].predicted);
}

TEST(NewPiece, RefusesAFolderInUseAndLeavesItAlone) {
  const fs::path dir = testing::FreshFolder("in_use");
  fs::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "mine";
  try {
    CreatePiece(dir);
    FAIL() << "wrote into a folder in use";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an empty folder"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "installation.json"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
}

}  // namespace
}  // namespace anamorph::piece
