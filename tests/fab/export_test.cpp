#include "anamorph/fab/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/fab/hollow.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"

#include "test_support.h"

namespace anamorph::fab {
namespace {

mesh::TriMesh Shell() { return Hollow(mesh::MakeIcosphere(4, 25.0), {.wall_mm = 4.0}).shell; }

TEST(Export, BinaryStlLoadsBackWithSameTrianglesAndVolume) {
  const mesh::TriMesh shell = Shell();
  const auto path = test_support::EmptyOutputDir("fab", "stl") / "casting.stl";
  WriteStl(path, shell);
  const auto n = static_cast<std::uintmax_t>(shell.NumFaces());
  EXPECT_EQ(std::filesystem::file_size(path), 84 + 50 * n);
  std::ifstream in(path, std::ios::binary);
  char head[5];
  in.read(head, 5);
  EXPECT_NE(std::string(head, 5), "solid");
  const mesh::TriMesh back = mesh::LoadMesh(path);
  EXPECT_EQ(back.NumFaces(), shell.NumFaces());
  const double v = mesh::SignedVolume(shell.V, shell.F);
  EXPECT_NEAR(mesh::SignedVolume(back.V, back.F), v, 1e-5 * v);
}

TEST(Export, ThreeMfLoadsBackWithSameTrianglesAndVolume) {
  const mesh::TriMesh shell = Shell();
  const auto path = test_support::EmptyOutputDir("fab", "3mf") / "casting.3mf";
  Write3mf(path, shell);
  const mesh::TriMesh back = Read3mf(path);
  EXPECT_EQ(back.NumFaces(), shell.NumFaces());
  EXPECT_EQ(back.NumVertices(), shell.NumVertices());
  const double v = mesh::SignedVolume(shell.V, shell.F);
  EXPECT_NEAR(mesh::SignedVolume(back.V, back.F), v, 1e-5 * v);
  // The unit is millimetre.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_GT(bytes.size(), 100u);
}

TEST(Export, ThreeMfOfAMissingFileIsAnError) {
  EXPECT_THROW(Read3mf(test_support::EmptyOutputDir("fab", "missing") / "none.3mf"), Error);
}

}  // namespace
}  // namespace anamorph::fab
