#include "anamorph/mesh/stl_reader.h"

#include <vector>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "weld.h"

namespace anamorph::mesh {
namespace {

constexpr std::size_t kHeaderBytes = 84;     // 80-byte comment + uint32 triangle count
constexpr std::size_t kTriangleBytes = 50;   // normal, 3 corners (float32), uint16 attribute

std::vector<Eigen::Vector3d> BinaryCorners(std::string_view data, const std::string& what) {
  ByteReader reader(data, what, 80);
  const std::uint32_t count = reader.ReadLE<std::uint32_t>("the triangle count");
  reader.RequireRecords(count, kTriangleBytes, "binary STL triangles");
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(std::size_t{count} * 3);
  for (std::uint32_t t = 0; t < count; ++t) {
    reader.Skip(12, "a facet normal");
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = reader.ReadLE<float>("a corner");
      corners.push_back(p);
    }
    reader.Skip(2, "a facet attribute");
  }
  return corners;
}

std::vector<Eigen::Vector3d> AsciiCorners(std::string_view data, const std::string& what) {
  TextTokens tokens(data);
  std::vector<Eigen::Vector3d> corners;
  std::string_view token;
  int in_facet = -1;  // corners of the open facet, -1 outside a facet
  int facets = 0;
  while (tokens.Next(&token)) {
    const std::string at = what + " line " + std::to_string(tokens.line());
    if (token == "facet") {
      if (in_facet >= 0) throw Error(at + ": 'facet' inside facet " + std::to_string(facets) + " (no 'endfacet')");
      in_facet = 0;
    } else if (token == "vertex") {
      if (in_facet < 0) throw Error(at + ": 'vertex' outside a facet");
      if (++in_facet > 3) throw Error(at + ": facet " + std::to_string(facets) + " has more than 3 vertices");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        if (!tokens.Next(&token)) throw Error(at + ": the file ends inside a 'vertex' line; is it complete?");
        if (!ParseDouble(token, &p[k])) {
          throw Error(what + " line " + std::to_string(tokens.line()) + ": vertex coordinate '" +
                      std::string(token.substr(0, 40)) + "' is not a number");
        }
      }
      corners.push_back(p);
    } else if (token == "endfacet") {
      if (in_facet != 3) {
        throw Error(at + ": facet " + std::to_string(facets) + " has " + std::to_string(std::max(in_facet, 0)) +
                    " vertices; an STL facet has exactly 3");
      }
      in_facet = -1;
      ++facets;
    }
  }
  if (in_facet >= 0) throw Error(what + ": the file ends inside facet " + std::to_string(facets) + "; is it complete?");
  return corners;
}

}  // namespace

TriMesh ReadStl(std::string_view data, const std::string& what) {
  const bool solid = data.substr(0, 5) == "solid";
  if (data.size() >= kHeaderBytes) {
    ByteReader reader(data, what, 80);
    const std::uint64_t count = reader.ReadLE<std::uint32_t>("the triangle count");
    const std::uint64_t expected = kHeaderBytes + kTriangleBytes * count;
    // Some binary writers start the comment with "solid" too: the length decides.
    if (data.size() == expected || (!solid && data.size() > expected)) return WeldCorners(BinaryCorners(data, what), what);
    if (!solid) {
      throw Error(what + ": binary STL header declares " + std::to_string(count) + " triangles (" +
                  std::to_string(expected) + " bytes), but the file has " + std::to_string(data.size()) +
                  " bytes; the file is truncated or the count is wrong");
    }
  } else if (!solid) {
    throw Error(what + ": " + std::to_string(data.size()) +
                " bytes is too short for a binary STL (84-byte header) and it does not start with 'solid'");
  }
  std::vector<Eigen::Vector3d> corners = AsciiCorners(data, what);
  if (corners.empty() && data.find('\0') != std::string_view::npos) {
    throw Error(what + " starts with 'solid' but is neither ASCII STL nor a binary STL whose triangle count "
                "matches its length; the file is truncated or corrupt");
  }
  return WeldCorners(corners, what);
}

}  // namespace anamorph::mesh
