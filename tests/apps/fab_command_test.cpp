// `anamorph fab`'s coordinate and list flags, parsed by CLI11: a malformed
// value is bad input that writes nothing; a good one reaches the outputs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "run_command.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

// A closed 20 mm cube, outward faces.
fs::path WriteCube(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path file = dir / "cube.obj";
  std::ofstream out(file);
  out << "v 0 0 0\nv 20 0 0\nv 20 20 0\nv 0 20 0\nv 0 0 20\nv 20 0 20\nv 20 20 20\nv 0 20 20\n"
         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  return file;
}

TEST(FabCommand, MalformedCoordinatesAreBadInputAndWriteNothing) {
  const fs::path dir = fs::temp_directory_path() / ("anamorph_fab_flags_" + std::to_string(::getpid()));
  const fs::path cube = WriteCube(dir);
  const fs::path out = dir / "out";
  const auto short_hole = RunAnamorph("fab '" + cube.string() + "' --out '" + out.string() + "' --hole-at 1,2");
  EXPECT_EQ(short_hole.exit_code, 1);
  EXPECT_NE(short_hole.err.find("--hole-at"), std::string::npos) << short_hole.err;
  const auto bad_dir = RunAnamorph("fab '" + cube.string() + "' --out '" + out.string() + "' --build-dir 0,x,1");
  EXPECT_EQ(bad_dir.exit_code, 1);
  EXPECT_NE(bad_dir.err.find("--build-dir"), std::string::npos) << bad_dir.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(FabCommand, CommaListsReachTheOutputs) {
  const fs::path dir = fs::temp_directory_path() / ("anamorph_fab_lists_" + std::to_string(::getpid()));
  const fs::path cube = WriteCube(dir);
  const fs::path out = dir / "out";
  const auto r = RunAnamorph("fab '" + cube.string() + "' --out '" + out.string() +
                             "' --wall 0 --no-images --quiet --formats stl,ply --build-dir 0,1,0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "casting.stl"));
  EXPECT_TRUE(fs::exists(out / "casting.ply"));
  EXPECT_FALSE(fs::exists(out / "casting.3mf"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::apps
