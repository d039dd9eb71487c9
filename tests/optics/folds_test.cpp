// Folds of a deformed sculpture: faces whose surface passes through another.
#include "anamorph/optics/folds.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "anamorph/mesh/primitives.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"

#include "test_support.h"

namespace anamorph::optics {
namespace {

mesh::TriMesh TwoTriangles(double second_z_shift) {
  // One triangle in z = 0; the other stands upright through it (or, shifted
  // up, clear above it).
  mesh::TriMesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 10, 0, 0, 0, 10, 0,  //
      2, 2, -5 + second_z_shift, 2, 2, 5 + second_z_shift, 6, 1, 0 + second_z_shift;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  return m;
}

TEST(Folds, ATriangleStandingThroughAnotherIsAFoldOfBoth) {
  const FoldReport crossing = FindFolds(TwoTriangles(0));
  EXPECT_EQ(crossing.folded_faces, (std::vector<int>{0, 1}));
  ASSERT_FALSE(crossing.crossings.empty());
  EXPECT_EQ(crossing.crossings.front(), std::make_pair(1, 0));  // an edge of the upright one crosses the flat one
  EXPECT_TRUE(FindFolds(TwoTriangles(5.5)).folded_faces.empty());
}

TEST(Folds, TheCsvNamesEachFoldedFaceOnceWithAFaceItMeets) {
  EXPECT_EQ(FoldedFacesCsv(FindFolds(TwoTriangles(0))), "face,other_face,other_faces\n0,1,1\n1,0,1\n");
  EXPECT_EQ(FoldedFacesCsv(FindFolds(TwoTriangles(5.5))), "face,other_face,other_faces\n");
  // Crossings either way round between the same faces count each face once.
  const FoldReport three{{2, 5, 7}, {{2, 5}, {5, 2}, {7, 2}}};
  EXPECT_EQ(FoldedFacesCsv(three), "face,other_face,other_faces\n2,5,2\n5,2,1\n7,2,1\n");
}

TEST(Folds, NeighboursAndAClosedKnotAreNoFolds) {
  // Faces that share an edge or a corner touch there; that is no fold.
  mesh::TorusKnotOptions knot{.p = 3, .q = 2, .radius = 80, .tube_radius = 22, .segments = 300, .sides = 24};
  EXPECT_TRUE(FindFolds(mesh::MakeTorusKnot(knot)).folded_faces.empty());
  // A tube fatter than the knot's strands are apart passes through itself.
  knot.tube_radius = 60;
  EXPECT_GT(FindFolds(mesh::MakeTorusKnot(knot)).folded_faces.size(), 100u);
}

TEST(Folds, SculptCountsThemInItsSummary) {
  // A convex mirror maps the knot one to one: no folds. Behind two ball
  // lenses the shadow policy pulls rays that cross behind the glass onto
  // each other: folds, named face by face.
  SculptOptions options;
  options.quiet = true;
  options.width = options.height = 64;
  EXPECT_TRUE(ComputeSculpt(LoadInstallation(test_support::ExampleInstallation("sphere-mirror")), options)
                  .folds.folded_faces.empty());
  const SculptResult glass = ComputeSculpt(LoadInstallation(test_support::ExampleInstallation("glass-spheres")), options);
  EXPECT_GT(glass.folds.folded_faces.size(), 1000u);
  const std::filesystem::path out = test_support::AbsentOutputDir("folds", "glass_spheres");
  std::filesystem::create_directories(out);
  const nlohmann::json summary = nlohmann::json::parse(WriteSculptOutputs(glass, out).json);
  EXPECT_EQ(summary["faces"]["folded"].get<size_t>(), glass.folds.folded_faces.size());
  EXPECT_EQ(summary["folds"]["crossings"].get<size_t>(), glass.folds.crossings.size());
  EXPECT_EQ(summary["folds"]["first_crossings"].size(), 50u);
  // All of them in the file the summary names: each folded face once, with a
  // face it meets in a crossing.
  ASSERT_EQ(summary["folds"]["file"], "folded_faces.csv");
  std::ifstream csv(out / summary["folds"]["file"].get<std::string>());
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, "face,other_face,other_faces");
  std::vector<int> listed;
  const std::set<std::pair<int, int>> crossings(glass.folds.crossings.begin(), glass.folds.crossings.end());
  while (std::getline(csv, line)) {
    int face = -1, other = -1, others = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%d", &face, &other, &others), 3) << line;
    listed.push_back(face);
    EXPECT_TRUE(crossings.count({face, other}) || crossings.count({other, face})) << line;
    EXPECT_GE(others, 1) << line;
  }
  EXPECT_EQ(listed.size(), summary["faces"]["folded"].get<size_t>());
  EXPECT_EQ(listed, glass.folds.folded_faces);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace anamorph::optics
