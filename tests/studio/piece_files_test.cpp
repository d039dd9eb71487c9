// Names from requests never reach outside the piece folder.
#include <gtest/gtest.h>

#include "anamorph/studio/piece_files.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

TEST(PieceFiles, FileNames) {
  EXPECT_NO_THROW(CheckFileName("bunny-2_v1.ply"));
  for (const std::string& bad : std::vector<std::string>{"", "../x.ply", "a/b.ply", ".hidden.ply", "a b.ply", "x\\y.ply", std::string(101, 'a')})
    EXPECT_THROW(CheckFileName(bad), RequestError) << bad;
}

TEST(PieceFiles, PieceNameIsTheFolderName) {
  EXPECT_EQ(PieceName("pieces/dome"), "dome");
  EXPECT_EQ(PieceName("pieces/dome/"), "dome");
  EXPECT_THROW(PieceName("pieces/my dome"), RequestError);
}

}  // namespace
}  // namespace anamorph::studio
