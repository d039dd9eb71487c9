// A corpus of malformed mesh and scan files fed to the real program: `fab`,
// `sculpt` (the broken mesh as the sculpture and as an optic's mesh) and
// `scan`. Every file must give exit code 1, a message naming the file and
// what is wrong, and nothing in the --out folder.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "run_command.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

struct BrokenFile {
  std::string name;                   // file name, its extension picks the format
  std::string bytes;
  std::vector<std::string> expected;  // the message names one of these problems
};

template <typename T>
void Put(std::string* out, T value, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  out->append(b, sizeof(T));
}

// A closed unit cube: 8 vertices, 12 outward triangles.
const int kFaces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                           {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
double Coordinate(int v, int k) { return (v >> k) & 1; }

std::string PlyHeader(const std::string& format, int vertices = 8, int faces = 12) {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string BinaryPly(bool big_endian, float nan_at_vertex_1 = 0, std::uint8_t list_count = 3) {
  std::string s = PlyHeader(big_endian ? "binary_big_endian" : "binary_little_endian");
  for (int v = 0; v < 8; ++v) {
    for (int k = 0; k < 3; ++k) {
      const float c = (v == 1 && k == 0 && nan_at_vertex_1 != 0) ? std::numeric_limits<float>::quiet_NaN()
                                                                  : static_cast<float>(Coordinate(v, k));
      Put<float>(&s, c, big_endian);
    }
  }
  for (const auto& f : kFaces) {
    s += static_cast<char>(list_count);
    for (int k : f) Put<std::int32_t>(&s, k, big_endian);
  }
  return s;
}

std::string AsciiPly(const std::string& header, const std::string& first_x = "0") {
  std::string s = header;
  for (int v = 0; v < 8; ++v) {
    s += (v == 1 ? first_x : std::to_string(static_cast<int>(Coordinate(v, 0)))) + " " +
         std::to_string(static_cast<int>(Coordinate(v, 1))) + " " + std::to_string(static_cast<int>(Coordinate(v, 2))) + "\n";
  }
  for (const auto& f : kFaces) s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return s;
}

std::string BinaryStl(std::uint32_t declared = 12, bool nan = false) {
  std::string s = std::string("binary cube").append(69, ' ');
  Put<std::uint32_t>(&s, declared, false);
  for (const auto& f : kFaces) {
    for (int k = 0; k < 3; ++k) Put<float>(&s, 0, false);
    for (int c : f)
      for (int k = 0; k < 3; ++k) {
        Put<float>(&s, nan && c == f[0] ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(Coordinate(c, k)), false);
      }
    s += "  ";
  }
  return s;
}

std::string AsciiStl(const std::string& first_vertex_keyword = "vertex", const std::string& first_x = "0") {
  std::string s = "solid cube\n";
  bool first = true;
  for (const auto& f : kFaces) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int c : f) {
      s += (first ? first_vertex_keyword + " " + first_x : "vertex " + std::to_string(static_cast<int>(Coordinate(c, 0)))) +
           " " + std::to_string(static_cast<int>(Coordinate(c, 1))) + " " +
           std::to_string(static_cast<int>(Coordinate(c, 2))) + "\n";
      first = false;
    }
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid cube\n";
}

std::string Obj(const std::string& first_x = "0", const std::string& last_face = "") {
  std::string s = "# cube\n";
  for (int v = 0; v < 8; ++v) {
    s += "v " + (v == 1 ? first_x : std::to_string(static_cast<int>(Coordinate(v, 0)))) + " " +
         std::to_string(static_cast<int>(Coordinate(v, 1))) + " " + std::to_string(static_cast<int>(Coordinate(v, 2))) + "\n";
  }
  for (int f = 0; f < 11; ++f) {
    s += "f " + std::to_string(kFaces[f][0] + 1) + " " + std::to_string(kFaces[f][1] + 1) + " " +
         std::to_string(kFaces[f][2] + 1) + "\n";
  }
  return s + (last_face.empty() ? "f 4 8 6\n" : last_face);
}

std::string Pcd(const std::string& data, int points = 6, const std::string& x_of_point_1 = "1") {
  std::string s = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                  std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) +
                  "\nDATA " + data + "\n";
  for (int i = 0; i < 6; ++i) {
    if (data == "ascii") {
      s += (i == 1 ? x_of_point_1 : std::to_string(i)) + " " + std::to_string(2 * i) + " 5\n";
    } else {
      for (float v : {static_cast<float>(i), 2.0f * i, 5.0f}) Put<float>(&s, v, false);
    }
  }
  return s;
}

// Where a good file is cut: at token starts, so fewer whole values remain.
std::vector<std::size_t> CutsAtTokenStarts(const std::string& s, std::size_t from, int count) {
  std::vector<std::size_t> starts;
  for (std::size_t i = from + 1; i < s.size(); ++i)
    if (std::isspace(static_cast<unsigned char>(s[i - 1])) && !std::isspace(static_cast<unsigned char>(s[i]))) starts.push_back(i);
  std::vector<std::size_t> out;
  for (int k = 0; k < count; ++k) out.push_back(starts[(starts.size() - 1) * k / std::max(count - 1, 1)]);
  return out;
}

std::vector<BrokenFile> MeshCorpus() {
  std::vector<BrokenFile> c;
  const std::vector<std::string> truncated = {"truncated", "declares", "ends inside", "end_header"};
  for (bool be : {false, true}) {
    const std::string tag = be ? "be" : "le", good = BinaryPly(be);
    const std::size_t body = good.find("end_header\n") + 11;
    c.push_back({"header_only_" + tag + ".ply", good.substr(0, body), {"declares 8 'vertex' items"}});
    for (std::size_t cut : {body + 50, body + 96 + 20, good.size() - 1}) {
      c.push_back({"cut" + std::to_string(cut) + "_" + tag + ".ply", good.substr(0, cut), truncated});
    }
    c.push_back({"list255_" + tag + ".ply", BinaryPly(be, 0, 255), {"list length of 255"}});
    c.push_back({"nan_" + tag + ".ply", BinaryPly(be, 1), {"vertex 1 has a non-finite coordinate", "point 1 has a NaN"}});
    std::string flipped = good;
    flipped[good.size() - (be ? 4 : 1)] = static_cast<char>(0x80);  // last index: a negative number
    c.push_back({"flipped_index_" + tag + ".ply", flipped, {"refers to vertex -"}});
    flipped = good;
    flipped[0] = static_cast<char>(flipped[0] ^ 0xFF);
    c.push_back({"flipped_magic_" + tag + ".ply", flipped, {"is not a PLY file"}});
    std::string lying = good;
    lying.replace(lying.find("element vertex 8"), 16, "element vertex 800000");
    c.push_back({"lying_vertices_" + tag + ".ply", lying, {"declares 800000 'vertex' items"}});
  }
  {
    const std::string good = AsciiPly(PlyHeader("ascii"));
    const std::size_t body = good.find("end_header\n") + 11;
    c.push_back({"empty.ply", "", {"is empty"}});
    for (std::size_t cut : CutsAtTokenStarts(good, body, 3)) {
      c.push_back({"cut" + std::to_string(cut) + "_ascii.ply", good.substr(0, cut), truncated});
    }
    c.push_back({"nan_ascii.ply", AsciiPly(PlyHeader("ascii"), "nan"), {"vertex 1 has a non-finite coordinate", "point 1 has a NaN"}});
    c.push_back({"text_ascii.ply", AsciiPly(PlyHeader("ascii"), "0x1"), {"'0x1' is not a number"}});
    std::string flipped = good;
    flipped[good.size() - 2] = '9';  // last index: vertex 9 of 8
    c.push_back({"flipped_index_ascii.ply", flipped, {"refers to vertex 9, but the file has 8 vertices"}});
    c.push_back({"lying_faces_ascii.ply", AsciiPly(PlyHeader("ascii", 8, 13)), truncated});
    std::string polygons = good;
    polygons.replace(polygons.find("element face"), 12, "element poly");
    c.push_back({"unknown_surface.ply", polygons, {"element 'poly (12)' is not a surface"}});
    std::string corners = good;
    corners.replace(corners.find("vertex_indices"), 14, "corner_indices");
    c.push_back({"unknown_face_list.ply", corners, {"element 'face' has no list property 'vertex_indices'"}});
  }
  {
    const std::string good = BinaryStl();
    c.push_back({"empty.stl", "", {"is empty"}});
    for (std::size_t cut : {std::size_t{40}, std::size_t{84}, std::size_t{84 + 50 * 6 + 7}, good.size() - 1}) {
      c.push_back({"cut" + std::to_string(cut) + ".stl", good.substr(0, cut),
                   {"too short for a binary STL", "declares 12 triangles"}});
    }
    c.push_back({"lying_count.stl", BinaryStl(1000), {"declares 1000 triangles"}});
    c.push_back({"nan.stl", BinaryStl(12, true), {"triangle 0 corner 0 has a non-finite coordinate"}});
    std::string flipped = good;
    flipped[81] = static_cast<char>(flipped[81] ^ 0x01);
    c.push_back({"flipped_count.stl", flipped, {"declares 268 triangles"}});
    const std::string ascii = AsciiStl();
    c.push_back({"cut_ascii.stl", ascii.substr(0, ascii.find("endloop", ascii.size() / 2)), {"ends inside facet"}});
    c.push_back({"flipped_ascii.stl", AsciiStl("wertex"), {"facet 0 has 2 vertices"}});
    c.push_back({"nan_ascii.stl", AsciiStl("vertex", "nan"), {"non-finite coordinate"}});
  }
  {
    c.push_back({"empty.obj", "", {"is empty"}});
    c.push_back({"cut.obj", Obj("0", "f 4 8"), {"a face with 2 corners"}});
    c.push_back({"bad_index.obj", Obj("0", "f 4 8 9\n"), {"face corner '9' refers to no vertex"}});
    c.push_back({"flipped.obj", Obj("0", "f 4 8 :\n"), {"face corner ':' refers to no vertex"}});
    c.push_back({"nan.obj", Obj("nan"), {"vertex 1 has a non-finite coordinate", "point 1 has a NaN"}});
    c.push_back({"text.obj", Obj("one"), {"'one' is not a number"}});
    c.push_back({"points_only.obj", Obj().substr(0, Obj().find("f ")), {"no triangles"}});
  }
  return c;
}

std::vector<BrokenFile> ScanOnlyCorpus() {
  std::vector<BrokenFile> c;
  for (const char* data : {"ascii", "binary"}) {
    const std::string tag = data, good = Pcd(data);
    c.push_back({"lying_points_" + tag + ".pcd", Pcd(data, 6000), {"declares 6000 points"}});
    c.push_back({"header_only_" + tag + ".pcd", good.substr(0, good.find("DATA") + 6 + tag.size()),
                 {"declares 6 points", "truncated"}});
    c.push_back({"cut_" + tag + ".pcd", good.substr(0, good.size() - 5), {"declares 6 points", "truncated"}});
  }
  c.push_back({"empty.pcd", "", {"is empty"}});
  c.push_back({"nan.pcd", Pcd("ascii", 6, "nan"), {"point 1 has a NaN"}});
  c.push_back({"text.pcd", Pcd("ascii", 6, "one"), {"'one' is not a number"}});
  std::string flipped = Pcd("binary");
  flipped.replace(flipped.find("WIDTH 6"), 7, "WIDTH 7");
  c.push_back({"flipped_width.pcd", flipped, {"does not match POINTS 6"}});
  c.push_back({"no_data.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n", {"no DATA line"}});
  c.push_back({"empty.xyz", "", {"is empty"}});
  c.push_back({"cut.xyz", "1 2 3\n4 5 6\n7 8", {"line 3: 2 values"}});
  c.push_back({"nan.xyz", "1 2 3\n4 nan 6\n", {"point 1 has a NaN"}});
  c.push_back({"flipped.xyz", "1 2 3\n4 5 6\n7 x 9\n", {"line 3: not a number"}});
  c.push_back({"columns.xyz", "1 2 3\n4 5 6 7 8 9 10 11\n", {"line 2: 8 values"}});
  return c;
}

class BrokenFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("anamorph_broken_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const BrokenFile& f) {
    const fs::path p = dir_ / f.name;
    std::ofstream(p, std::ios::binary) << f.bytes;
    return p;
  }

  // Runs `arguments --out OUT`; checks exit 1, the file's name and one of
  // the expected problems in the message, and no OUT folder.
  void ExpectRefused(const std::string& arguments, const BrokenFile& f) {
    const fs::path out = dir_ / "out";
    const auto r = RunAnamorph(arguments + " --out '" + out.string() + "'");
    const std::string context = arguments + "\nstderr: " + r.err;
    EXPECT_EQ(r.exit_code, 1) << context;
    EXPECT_NE(r.err.find(f.name), std::string::npos) << "the message does not name the file: " << context;
    const bool named = std::any_of(f.expected.begin(), f.expected.end(),
                                   [&](const std::string& e) { return r.err.find(e) != std::string::npos; });
    EXPECT_TRUE(named) << "the message does not say what is wrong (expected '" << f.expected[0] << "'): " << context;
    EXPECT_FALSE(fs::exists(out)) << context;
    fs::remove_all(out);
  }

  std::string Installation(const std::string& sculpture, const std::string& optics) {
    const fs::path path = dir_ / "installation.json";
    std::ofstream(path) << "{ \"viewer\": { \"eye\": [0, -1000, 0], \"look_at\": [0, 0, 0], \"fov_deg\": 20 },\n"
                        << "  \"sculpture\": " << sculpture << ",\n  \"optics\": " << optics << " }\n";
    return "'" + path.string() + "'";
  }

  fs::path dir_;
};

TEST_F(BrokenFilesTest, FabRefusesEveryBrokenMesh) {
  for (const BrokenFile& f : MeshCorpus()) ExpectRefused("fab '" + Write(f).string() + "'", f);
}

// Two tests, so that ctest -j runs them side by side.
TEST_F(BrokenFilesTest, SculptRefusesEveryBrokenMeshAsTheSculpture) {
  const std::string ball = R"([{ "name": "ball", "material": "mirror", "shape": { "type": "sphere", "radius": 100 } }])";
  for (const BrokenFile& f : MeshCorpus()) {
    const std::string mesh = Write(f).filename().string();  // relative to the installation file
    ExpectRefused("sculpt --quiet " + Installation(R"({ "mesh": ")" + mesh + R"(", "transform": { "scale": 50 } })", ball), f);
  }
}

TEST_F(BrokenFilesTest, SculptRefusesEveryBrokenMeshAsAnOpticsMesh) {
  const std::string knot = R"({ "shape": { "type": "torus_knot" }, "transform": { "translate": [0, 200, 0], "scale": 20 } })";
  for (const BrokenFile& f : MeshCorpus()) {
    const std::string mesh = Write(f).filename().string();
    ExpectRefused("sculpt --quiet " +
                      Installation(knot, R"([{ "name": "broken", "material": "mirror", "mesh": ")" + mesh + R"(" }])"),
                  f);
  }
}

TEST_F(BrokenFilesTest, ScanRefusesEveryBrokenScan) {
  std::vector<BrokenFile> corpus = MeshCorpus();
  for (BrokenFile& f : ScanOnlyCorpus()) corpus.push_back(std::move(f));
  for (const BrokenFile& f : corpus) {
    if (f.name == "unknown_surface.ply") continue;  // a scan needs only the points
    ExpectRefused("scan '" + Write(f).string() + "'", f);
  }
}

}  // namespace
}  // namespace anamorph::apps
