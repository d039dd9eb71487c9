// Names and paths from requests never reach outside the piece folder.
#include <gtest/gtest.h>

#include <fstream>

#include "anamorph/studio/piece_files.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

namespace fs = std::filesystem;

int StatusOf(const fs::path& root, const std::string& relative) {
  try {
    ResolveInside(root, relative);
  } catch (const RequestError& e) {
    return e.status();
  }
  return 200;
}

TEST(PieceFiles, FileNames) {
  EXPECT_NO_THROW(CheckFileName("bunny-2_v1.ply"));
  for (const std::string& bad : std::vector<std::string>{"", "../x.ply", "a/b.ply", ".hidden.ply", "a b.ply", "x\\y.ply", std::string(101, 'a')})
    EXPECT_THROW(CheckFileName(bad), RequestError) << bad;
}

TEST(PieceFiles, PathsStayInside) {
  const fs::path root = fs::path(ANAMORPH_BINARY_DIR) / "test_out/studio/piece_files/piece";
  fs::remove_all(root.parent_path());
  fs::create_directories(root / "fab");
  std::ofstream(root / "fab/report.json") << "{}";
  std::ofstream(root.parent_path() / "secret.txt") << "secret";
  fs::create_symlink(root.parent_path() / "secret.txt", root / "fab/link.txt");
  EXPECT_EQ(StatusOf(root, "fab/report.json"), 200);
  EXPECT_EQ(ResolveInside(root, "fab/report.json"), root / "fab/report.json");
  EXPECT_EQ(StatusOf(root, "../secret.txt"), 400);
  EXPECT_EQ(StatusOf(root, "fab/../../secret.txt"), 400);
  EXPECT_EQ(StatusOf(root, "/etc/passwd"), 400);
  EXPECT_EQ(StatusOf(root, "fab//report.json"), 400);
  EXPECT_EQ(StatusOf(root, "fab/.report.json"), 400);
  EXPECT_EQ(StatusOf(root, "fab/link.txt"), 400);  // a symbolic link out of the folder
  EXPECT_EQ(StatusOf(root, "fab/missing.json"), 404);
  EXPECT_EQ(StatusOf(root, "fab"), 404);  // a folder is no file
}

TEST(PieceFiles, PieceNameIsTheFolderName) {
  EXPECT_EQ(PieceName("pieces/dome"), "dome");
  EXPECT_EQ(PieceName("pieces/dome/"), "dome");
  EXPECT_THROW(PieceName("pieces/my dome"), RequestError);
}

}  // namespace
}  // namespace anamorph::studio
