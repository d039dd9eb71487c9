#include "anamorph/mesh/io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/signed_volume.h"
#include "test_support.h"

namespace anamorph::mesh {
namespace {

namespace fs = std::filesystem;

class MeshIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::EmptyOutputDir("mesh_io", ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(MeshIoTest, PlyRoundTripKeepsVertexOrderNormalsAndColours) {
  TriMesh mesh = MakeIcosphere(2, 10.0);
  mesh.C = Colors::Constant(mesh.NumVertices(), 3, 200);
  mesh.C(5, 0) = 17;
  for (bool binary : {true, false}) {
    const fs::path path = dir_ / (binary ? "b.ply" : "a.ply");
    SaveMesh(path, mesh, {.binary = binary});
    const TriMesh back = LoadMesh(path);
    ASSERT_EQ(back.NumVertices(), mesh.NumVertices());
    ASSERT_EQ(back.NumFaces(), mesh.NumFaces());
    EXPECT_EQ(back.F, mesh.F);
    EXPECT_LT((back.V - mesh.V).cwiseAbs().maxCoeff(), 1e-5);
    ASSERT_TRUE(back.HasNormals());
    EXPECT_LT((back.N - mesh.N).cwiseAbs().maxCoeff(), 1e-5);
    ASSERT_TRUE(back.HasColors());
    EXPECT_EQ(back.C(5, 0), 17);
    EXPECT_EQ(back.C(6, 1), 200);
  }
}

TEST_F(MeshIoTest, StlAndObjMergeCornersIntoSharedVertices) {
  const TriMesh mesh = MakeIcosphere(2, 10.0);
  for (const char* name : {"s.stl", "t.stl", "o.obj"}) {
    const fs::path path = dir_ / name;
    SaveMesh(path, mesh, {.binary = std::string(name) == "s.stl"});
    const TriMesh back = LoadMesh(path);
    EXPECT_EQ(back.NumVertices(), mesh.NumVertices()) << name;
    EXPECT_EQ(back.NumFaces(), mesh.NumFaces()) << name;
    EXPECT_NEAR(SignedVolume(back.V, back.F), SignedVolume(mesh.V, mesh.F), 1e-3) << name;
  }
}

TEST_F(MeshIoTest, BinaryStlHasStandardSize) {
  const TriMesh mesh = MakeIcosphere(1);
  const fs::path path = dir_ / "m.stl";
  SaveMesh(path, mesh);
  EXPECT_EQ(fs::file_size(path), 84u + 50u * static_cast<unsigned>(mesh.NumFaces()));
}

TEST_F(MeshIoTest, MissingFileNamesThePath) {
  try {
    LoadMesh(dir_ / "nope.ply");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.ply' does not exist"), std::string::npos) << e.what();
  }
}

TEST_F(MeshIoTest, UnknownExtensionIsRefused) {
  std::ofstream(dir_ / "m.xyz") << "1 2 3\n";
  EXPECT_THROW(LoadMesh(dir_ / "m.xyz"), Error);
  EXPECT_THROW(SaveMesh(dir_ / "m.xyz", MakeIcosphere(0)), Error);
  EXPECT_FALSE(fs::exists(dir_ / "m.xyz.tmp"));
}

TEST_F(MeshIoTest, PointCloudIsNotAMesh) {
  std::ofstream(dir_ / "cloud.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                       "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  try {
    LoadMesh(dir_ / "cloud.ply");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point cloud"), std::string::npos) << e.what();
  }
}

TEST_F(MeshIoTest, NanCoordinateIsRefusedWithItsVertex) {
  std::ofstream(dir_ / "nan.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                     "end_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n";
  try {
    LoadMesh(dir_ / "nan.ply");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 1"), std::string::npos) << e.what();
  }
}

TEST_F(MeshIoTest, FailedWriteLeavesNothing) {
  TriMesh bad = MakeIcosphere(0);
  bad.V(0, 0) = std::nan("");
  EXPECT_THROW(SaveMesh(dir_ / "bad.ply", bad), Error);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace anamorph::mesh
