// Meshes as binary PLY bytes: what the project's own PLY reader reads back.
#include "anamorph/mesh/encode.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "error_message.h"

namespace anamorph::mesh {
namespace {

TEST(EncodeBinaryPly, ReadsBackWithTheSameVerticesAndFaces) {
  TorusKnotOptions knot;
  knot.segments = 60;
  knot.sides = 8;
  knot.radius = 80;
  knot.tube_radius = 20;
  const TriMesh mesh = MakeTorusKnot(knot);
  const std::string bytes = EncodeBinaryPly(mesh, "the knot");
  const size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u) << header;
  EXPECT_NE(header.find("element vertex 480\n"), std::string::npos) << header;
  EXPECT_NE(header.find("element face 960\n"), std::string::npos) << header;
  // float32 x, y, z per vertex; uchar 3 and three int32 per face: nothing else.
  EXPECT_EQ(bytes.size(), end + 11 + 12u * 480 + 13u * 960);
  const TriMesh back = ParseMesh(bytes, ".ply", "the encoded knot");
  EXPECT_EQ(back.F, mesh.F);
  ASSERT_EQ(back.NumVertices(), mesh.NumVertices());
  EXPECT_LT((back.V - mesh.V).cwiseAbs().maxCoeff(), 1e-4);  // float32 of coordinates up to ~100 mm
  EXPECT_FALSE(back.HasNormals());
}

TEST(EncodeBinaryPly, RefusesAMeshWithoutFacesNamingIt) {
  TriMesh points;
  points.V = Vertices::Zero(3, 3);
  const std::string message = test_support::MessageOf([&] { EncodeBinaryPly(points, "the deformed sculpture"); });
  EXPECT_EQ(message.rfind("the deformed sculpture: empty mesh (3 vertices, 0 faces)", 0), 0u) << message;
}

}  // namespace
}  // namespace anamorph::mesh
