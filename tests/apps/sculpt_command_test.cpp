// `anamorph sculpt` as a user meets it: every bad input gives a message
// naming the problem, exit code 1, and leaves no output behind.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "run_command.h"
#include "test_support.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

class SculptCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::EmptyOutputDir("sculpt_command", ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes an installation whose parts can be swapped for broken ones.
  std::string Installation(const std::string& sculpture, const std::string& optics, const std::string& extra = "") {
    const fs::path path = dir_ / "installation.json";
    std::ofstream(path) << "{ \"viewer\": { \"eye\": [0, -1000, 0], \"look_at\": [0, 0, 0], \"fov_deg\": 20 },\n"
                        << "  \"sculpture\": " << sculpture << ",\n  \"optics\": " << optics << extra << " }\n";
    return path.string();
  }
  void ExpectRefused(const std::string& installation, const std::string& message) {
    const auto r = RunAnamorph("sculpt " + installation + " --out " + (dir_ / "out").string() + " --quiet");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << "stderr: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
    for (const auto& entry : fs::directory_iterator(dir_)) {
      EXPECT_EQ(entry.path().filename().string().find(".out.partial"), std::string::npos) << entry.path();
    }
  }
  const std::string knot_ = R"({ "shape": { "type": "torus_knot" }, "transform": { "translate": [0, 200, 0], "scale": 20 } })";
  const std::string ball_ = R"([{ "name": "ball", "material": "mirror", "shape": { "type": "sphere", "radius": 100 } }])";
  fs::path dir_;
};

TEST_F(SculptCommandTest, WritesTheOutputContract) {
  const auto r = RunAnamorph("sculpt " + Installation(knot_, ball_) + " --out " + (dir_ / "out").string() + " --quiet --json --width 64 --height 64");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"agreement\""), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  for (const char* f : {"sculpture.ply", "target.ply", "optics/ball.ply", "summary.json", "view_intended.png",
                        "view_physical.png", "error.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
}

// --povray: POV-Ray's own per-pixel error of the physical view, beside ours.
TEST_F(SculptCommandTest, PovrayReportsItsOwnErrorBesideOurs) {
  const auto r = RunAnamorph("sculpt " + test_support::ExampleInstallation("sphere-mirror").string() + " --out " +
                             (dir_ / "out").string() + " --quiet --json --width 96 --height 96 --povray");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json v = nlohmann::json::parse(r.out)["verification"];
  const nlohmann::json& pov = v["povray"];
  EXPECT_GT(pov["both_pixels"].get<int>(), v["both_pixels"].get<int>() * 9 / 10);
  EXPECT_LT(pov["error_px_median"].get<double>(), 0.05);
  EXPECT_NEAR(pov["error_px_median"].get<double>(), v["error_px_median"].get<double>(), 0.01);
  EXPECT_GE(pov["error_px_p95"].get<double>(), pov["error_px_median"].get<double>());
  for (const char* key : {"image", "barycentric_image", "scene"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / pov[key].get<std::string>())) << key;
  }
}

TEST_F(SculptCommandTest, MissingInstallationFile) {
  ExpectRefused((dir_ / "nope.json").string(), "installation file '" + (dir_ / "nope.json").string() + "' does not exist");
}

TEST_F(SculptCommandTest, UnknownKey) {
  ExpectRefused(Installation(knot_, ball_, R"(, "deformation": { "mu": 1, "muu": 2 })"),
                "installation.json.deformation: unknown key \"muu\"");
}

TEST_F(SculptCommandTest, MissingMeshFile) {
  ExpectRefused(Installation(R"({ "mesh": "head.ply" })", ball_), "installation.json.sculpture.mesh = \"head.ply\": file");
}

TEST_F(SculptCommandTest, WrongType) {
  ExpectRefused(Installation(knot_, R"([{ "name": "ball", "material": "mirror", "shape": { "type": "sphere", "radius": "big" } }])"),
                "optics[0].shape.radius = \"big\": must be a number");
}

TEST_F(SculptCommandTest, NonFiniteNumber) {
  ExpectRefused(Installation(knot_, ball_, R"(, "deformation": { "delta": 1e400 })"), "\"delta\" = 1e400 is not a finite number");
}

TEST_F(SculptCommandTest, ViewerInsideAnOpticalElement) {
  ExpectRefused(Installation(knot_, R"([{ "name": "room", "material": "mirror", "shape": { "type": "sphere", "radius": 5000 } }])"),
                "viewer.eye is inside optical element \"room\"");
}

TEST_F(SculptCommandTest, EmptyMesh) {
  std::ofstream(dir_ / "empty.ply") << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                       "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  ExpectRefused(Installation(R"({ "mesh": "empty.ply" })", ball_), "empty.ply");
}

TEST_F(SculptCommandTest, NothingSeenThroughTheOptics) {
  ExpectRefused(Installation(R"({ "shape": { "type": "torus_knot" }, "transform": { "translate": [0, -500, 0], "scale": 20 } })", ball_),
                "no vertex of the sculpture is seen through the optics");
}

TEST_F(SculptCommandTest, HelpListsCommandsAndExample) {
  const auto top = RunAnamorph("--help");
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("sculpt"), std::string::npos);
  const auto sculpt = RunAnamorph("sculpt --help");
  EXPECT_NE(sculpt.out.find("Example: anamorph sculpt"), std::string::npos);
  EXPECT_EQ(RunAnamorph("sculpt").exit_code, 1);  // missing arguments are bad input
}

TEST_F(SculptCommandTest, WarnsWhenAClosedTargetComesOutOpen) {
  // Torn at the rims of the glass spheres and left open (no caps); nothing
  // torn behind the water jar.
  const std::string warning = "warning: the target is closed but the deformed sculpture is not";
  std::ifstream in(test_support::ExampleInstallation("glass-spheres"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key = "\"unmapped\": \"keep\"";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.rfind(key), key.size(), key + ", \"cap_torn\": false");  // the last: the first is in a comment
  std::ofstream(dir_ / "open_spheres.json") << text;
  const auto torn = RunAnamorph("sculpt " + (dir_ / "open_spheres.json").string() + " --out " +
                                (dir_ / "spheres").string() + " --width 32 --height 32");
  ASSERT_EQ(torn.exit_code, 0) << torn.err;
  EXPECT_NE(torn.err.find(warning), std::string::npos) << torn.err;
  EXPECT_NE(torn.err.find("open edges in"), std::string::npos) << torn.err;
  const auto whole = RunAnamorph("sculpt " + test_support::ExampleInstallation("water-jar").string() + " --out " +
                                 (dir_ / "jar").string() + " --width 32 --height 32");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(whole.err.find(warning), std::string::npos) << whole.err;
}

}  // namespace
}  // namespace anamorph::apps
