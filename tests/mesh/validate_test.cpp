#include "anamorph/mesh/validate.h"

#include <gtest/gtest.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/primitives.h"

namespace anamorph::mesh {
namespace {

std::string MessageOf(const TriMesh& mesh) {
  try {
    ValidateMesh(mesh, "m.ply");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Validate, NamesTheProblemAndWhere) {
  TriMesh mesh = MakeIcosphere(1);
  EXPECT_EQ(MessageOf(mesh), "");
  TriMesh inf = mesh;
  inf.V(7, 2) = std::numeric_limits<double>::infinity();
  EXPECT_NE(MessageOf(inf).find("m.ply: vertex 7 has a non-finite"), std::string::npos);
  TriMesh range = mesh;
  range.F(3, 1) = 1000;
  EXPECT_NE(MessageOf(range).find("face 3 refers to vertex 1000"), std::string::npos);
  TriMesh repeated = mesh;
  repeated.F(2, 1) = repeated.F(2, 0);
  EXPECT_NE(MessageOf(repeated).find("face 2 repeats"), std::string::npos);
  TriMesh flat = mesh;
  flat.V.row(flat.F(4, 1)) = flat.V.row(flat.F(4, 0));
  EXPECT_NE(MessageOf(flat).find("zero area"), std::string::npos);
  EXPECT_NE(MessageOf(TriMesh{}).find("empty mesh"), std::string::npos);
}

}  // namespace
}  // namespace anamorph::mesh
