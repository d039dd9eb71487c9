// The bounds-checked PLY/STL/OBJ readers: formats, triangle strips, and
// malformed files that must give an anamorph::Error, never a crash.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/ply_reader.h"
#include "anamorph/mesh/signed_volume.h"
#include "anamorph/mesh/validate.h"

namespace anamorph::mesh {
namespace {

const std::string kWhat = "mesh file 'm.ply'";

template <typename T>
void Put(std::string* out, T value, bool big_endian) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian) std::reverse(bytes, bytes + sizeof(T));
  out->append(bytes, sizeof(T));
}

// A unit cube (8 vertices, 12 triangles, outward) as binary PLY.
std::string CubePly(bool big_endian, std::uint8_t list_count_override = 0) {
  std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 8; ++v) {
    Put<float>(&s, static_cast<float>(v & 1), big_endian);
    Put<float>(&s, static_cast<float>((v >> 1) & 1), big_endian);
    Put<float>(&s, static_cast<float>((v >> 2) & 1), big_endian);
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) {
    s += static_cast<char>(list_count_override ? list_count_override : 3);
    for (int k : f) Put<std::int32_t>(&s, k, big_endian);
  }
  return s;
}

std::string ErrorOf(const std::string& data, const std::string& extension) {
  try {
    ParseMesh(data, extension, "mesh file 'm" + extension + "'");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MeshReaders, BinaryPlyLittleAndBigEndianGiveTheSameCube) {
  for (bool big_endian : {false, true}) {
    const TriMesh m = ParseMesh(CubePly(big_endian), ".ply", kWhat);
    ASSERT_EQ(m.NumVertices(), 8);
    ASSERT_EQ(m.NumFaces(), 12);
    EXPECT_EQ(m.V.row(7), Eigen::RowVector3d(1, 1, 1));
    EXPECT_EQ(m.F.row(3), Eigen::RowVector3i(5, 7, 6));
    EXPECT_NEAR(SignedVolume(m.V, m.F), 1.0, 1e-12) << big_endian;
  }
}

TEST(MeshReaders, TriangleStripsKeepTheirWindingAndRestartAtMinusOne) {
  // A 3 x 2 grid as one strip, then a restart and the same first quad again
  // from the other side of the strip: 4 + 2 triangles, all facing -z.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n"
      "11 0 3 1 4 2 5 -1 0 3 1 4\n";
  const TriMesh m = ParseMesh(ply, ".ply", kWhat);
  ASSERT_EQ(m.NumFaces(), 6);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 3, 1));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(1, 3, 4));  // odd: first two corners swapped
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(1, 4, 2));
  EXPECT_EQ(m.F.row(3), Eigen::RowVector3i(2, 4, 5));
  EXPECT_EQ(m.F.row(4), Eigen::RowVector3i(0, 3, 1));
  EXPECT_EQ(m.F.row(5), Eigen::RowVector3i(1, 3, 4));
  double area = 0;
  for (int f = 0; f < m.NumFaces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    EXPECT_LT(n.z(), 0) << "triangle " << f << " flipped";
    area += n.norm() / 2;
  }
  EXPECT_DOUBLE_EQ(area, 3.0);
}

TEST(MeshReaders, StripJoiningTrianglesAreDropped) {
  // 0 3 1 4 4 1 1 2 ...: the repeated indices only join two strips.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n"
      "6 0 3 1 4 4 2\n";
  const TriMesh m = ParseMesh(ply, ".ply", kWhat);
  ASSERT_EQ(m.NumFaces(), 2);
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(1, 3, 4));
}

TEST(MeshReaders, FaceElementNotUnderstoodIsRefusedByName) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string body = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_NE(ErrorOf(head + "element face 1\nproperty list uchar int corners\n" + body, ".ply").find("element 'face'"),
            std::string::npos);
  const std::string polygons = ErrorOf(head + "element polygons 1\nproperty list uchar int vertex_indices\n" + body, ".ply");
  EXPECT_NE(polygons.find("'polygons (1)'"), std::string::npos) << polygons;
  EXPECT_NE(polygons.find("m.ply"), std::string::npos) << polygons;
}

TEST(MeshReaders, MalformedPlyIsAnErrorNamingTheFile) {
  const std::string good = CubePly(false);
  const std::size_t body = good.find("end_header\n") + 11;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {good.substr(0, body), "declares 8 'vertex' items"},     // header, no body
      {good.substr(0, body + 100), "truncated"},               // body cut in the faces
      {CubePly(false, 255), "list length of 255"},             // face list count 255, short data
      {"ply\nformat ascii 1.0\nelement vertex 3\n", "no 'end_header'"},
      {"plx\n", "does not start with the line 'ply'"},
  };
  for (const auto& [data, expected] : cases) {
    const std::string message = ErrorOf(data, ".ply");
    EXPECT_NE(message.find("m.ply"), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  std::string out_of_range = CubePly(false);
  out_of_range[out_of_range.size() - 4] = 9;  // last index of the last face: vertex 9 of 8
  EXPECT_NE(ErrorOf(out_of_range, ".ply").find("refers to vertex 9, but the file has 8 vertices"), std::string::npos);
  std::string nan = CubePly(false);
  const float quiet_nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + body + 12, &quiet_nan, 4);  // vertex 1's x
  EXPECT_NE(ErrorOf(nan, ".ply").find("vertex 1 has a non-finite coordinate"), std::string::npos);
}

// Every truncation and every flipped byte of a good file: an Error or a
// valid mesh, never a crash or another exception.
TEST(MeshReaders, EveryTruncationAndFlippedByteIsAnErrorOrAValidMesh) {
  std::vector<std::pair<std::string, std::string>> files = {
      {CubePly(false), ".ply"}, {CubePly(true), ".ply"}};
  {
    std::string ascii = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n";
    files.push_back({ascii, ".ply"});
    files.push_back({"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                     "endfacet\nendsolid s\n", ".stl"});
    files.push_back({"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 -2\n", ".obj"});
    std::string stl(80, ' ');
    Put<std::uint32_t>(&stl, 2, false);
    for (int t = 0; t < 2; ++t) {
      for (int k = 0; k < 3; ++k) Put<float>(&stl, 0, false);
      for (int c = 0; c < 9; ++c) Put<float>(&stl, static_cast<float>((c + t) % 4 == 0), false);
      stl += "  ";
    }
    files.push_back({stl, ".stl"});
  }
  int errors = 0, loaded = 0;
  for (const auto& [good, ext] : files) {
    std::vector<std::string> variants;
    for (std::size_t n = 0; n < good.size(); ++n) variants.push_back(good.substr(0, n));
    for (std::size_t i = 0; i < good.size(); ++i) {
      for (unsigned char mask : {0x01, 0x80, 0xFF}) {
        std::string flipped = good;
        flipped[i] = static_cast<char>(flipped[i] ^ mask);
        variants.push_back(flipped);
      }
    }
    for (const std::string& data : variants) {
      try {
        const TriMesh m = ParseMesh(data, ext, "mesh file 'm" + ext + "'");
        ValidateMesh(m, "reloaded", {.allow_degenerate_faces = true});
        ++loaded;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'m" + ext + "'"), std::string::npos) << e.what();
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 1000);
  EXPECT_GT(loaded, 100);  // flipped bits inside coordinates still load
}

TEST(MeshReaders, StlWithALyingCountOrAShortFacetIsRefused) {
  std::string stl(80, ' ');
  Put<std::uint32_t>(&stl, 1000, false);
  stl += std::string(50, '\0');
  EXPECT_NE(ErrorOf(stl, ".stl").find("declares 1000 triangles (50084 bytes), but the file has 134 bytes"),
            std::string::npos);
  const std::string two = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n";
  EXPECT_NE(ErrorOf(two, ".stl").find("facet 0 has 2 vertices"), std::string::npos);
  const std::string nan = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
                          "endloop\nendfacet\n";
  EXPECT_NE(ErrorOf(nan, ".stl").find("triangle 0 corner 1 has a non-finite coordinate"), std::string::npos);
}

TEST(MeshReaders, ObjPolygonsNegativeIndicesAndBadCorners) {
  const TriMesh m = ParseMesh("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1 -1//1\n", ".obj", kWhat);
  ASSERT_EQ(m.NumFaces(), 2);
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  ASSERT_TRUE(m.HasNormals());
  EXPECT_EQ(m.N.row(3), Eigen::RowVector3d(0, 0, 1));
  EXPECT_NE(ErrorOf("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n", ".obj").find("line 4: face corner '4' refers to no vertex"),
            std::string::npos);
  EXPECT_NE(ErrorOf("v 0 0 0\nv 1 x 0\n", ".obj").find("line 2: 'x' is not a number"), std::string::npos);
  EXPECT_NE(ErrorOf("v 0 0 0\nv 1 0 0\nf 1 2\n", ".obj").find("a face with 2 corners"), std::string::npos);
}

TEST(MeshReaders, PointsOnlyReadSkipsFacesItCannotUse) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
      "property float intensity\nelement face 1\nproperty list uchar int corners\nend_header\n"
      "0 0 0 7\n1 2 3 9\n2 0 1\n";
  const PlyContents c = ReadPly(ply, kWhat, {.read_faces = false});
  ASSERT_EQ(c.mesh.NumVertices(), 2);
  EXPECT_EQ(c.mesh.V.row(1), Eigen::RowVector3d(1, 2, 3));
  ASSERT_EQ(c.intensity.size(), 2);
  EXPECT_EQ(c.intensity[1], 9);
}

}  // namespace
}  // namespace anamorph::mesh
