// `anamorph sculpt` on the bundled examples: the verification render is the
// correctness measure.
#include "anamorph/optics/sculpt.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "anamorph/mesh/analyse_edges.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/signed_volume.h"

#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

using test_support::ExampleInstallation;
using test_support::ReadJsonFile;

TEST(Sculpt, SphereMirrorIsRightToAPixel) {
  const fs::path out = test_support::AbsentOutputDir("sculpt", "sphere_mirror");
  const SculptSummary s = RunSculpt(ExampleInstallation("sphere-mirror"), out, {.width = 512, .height = 512, .quiet = true});
  EXPECT_GE(s.agreement, 0.99);
  EXPECT_LT(s.error_px_p95, 1.0);
  const nlohmann::json j = ReadJsonFile(out / "summary.json");
  EXPECT_EQ(j["verification"]["width"], 512);
  EXPECT_DOUBLE_EQ(j["verification"]["agreement"].get<double>(), s.agreement);
  EXPECT_EQ(j["vertices"]["total"].get<int>(), j["vertices"]["mapped"].get<int>() + j["vertices"]["unmapped"].get<int>());
  for (const char* key : {"trace", "render_physical", "total"}) EXPECT_TRUE(j["timing_s"].contains(key)) << key;
  // The outputs load back: same vertex order and faces as the target, outward.
  const mesh::TriMesh sculpture = mesh::LoadMesh(out / "sculpture.ply");
  const mesh::TriMesh target = mesh::LoadMesh(out / "target.ply");
  EXPECT_EQ(sculpture.NumVertices(), target.NumVertices());
  EXPECT_EQ(sculpture.NumFaces(), target.NumFaces());
  EXPECT_GT(mesh::SignedVolume(sculpture.V, sculpture.F), 0);
  EXPECT_TRUE(mesh::LoadMesh(out / "optics" / "ball.ply").HasNormals());
  for (const char* image : {"view_intended.png", "view_physical.png", "error.png", "view_artifacts.png", "side_view.png",
                            "mask_R.png", "mask_O.png", "mask_P.png"}) {
    EXPECT_TRUE(fs::exists(out / image)) << image;
  }
  // The classic convex case is free of artifacts.
  EXPECT_EQ(j["artifacts"]["R"], 0);
  EXPECT_EQ(j["artifacts"]["O"], 0);
  EXPECT_EQ(j["artifacts"]["P"], 0);
  EXPECT_DOUBLE_EQ(j["artifacts"]["weights"]["w0_reflection"].get<double>(), 0.1);
  fs::remove_all(out);
}

TEST(Sculpt, GlassSpheresMedianErrorIsBelowAPixel) {
  const fs::path out = test_support::AbsentOutputDir("sculpt", "glass_spheres");
  const SculptSummary s = RunSculpt(ExampleInstallation("glass-spheres"), out, {.width = 512, .height = 512, .quiet = true});
  EXPECT_LT(s.error_px_median, 1.0);
  EXPECT_GT(s.mapped, 0);
  EXPECT_GT(s.unmapped, 0);  // the parts seen past the spheres stay
  // Torn at the spheres' rims, and capped: the closed knot comes out closed, and says so.
  const nlohmann::json faces = ReadJsonFile(out / "summary.json")["faces"];
  EXPECT_TRUE(faces["target_closed"].get<bool>());
  EXPECT_GT(faces["torn"].get<int>(), 0);
  EXPECT_GT(faces["torn_loops"].get<int>(), 0);
  EXPECT_EQ(faces["capped_loops"], faces["torn_loops"]);
  EXPECT_EQ(faces["uncapped_loops"], 0);
  EXPECT_TRUE(faces["closed"].get<bool>());
  EXPECT_EQ(faces["border_edges"], 0);
  const mesh::TriMesh sculpture = mesh::LoadMesh(out / "sculpture.ply");
  EXPECT_TRUE(mesh::AnalyseEdges(sculpture.F, sculpture.NumVertices()).Closed());
  EXPECT_EQ(faces["first_cap_face"].get<int>() + faces["cap_faces"].get<int>(), sculpture.NumFaces());
  fs::remove_all(out);
}

TEST(Sculpt, WaterJarRefractsEveryVertexFourTimes) {
  // Glass jar (a closed mesh) holding water (an analytic cylinder against
  // its inner wall): air > glass > water > glass > air for the whole target.
  const fs::path out = test_support::AbsentOutputDir("sculpt", "water_jar");
  const SculptSummary s = RunSculpt(ExampleInstallation("water-jar"), out, {.width = 256, .height = 256, .quiet = true});
  const nlohmann::json j = ReadJsonFile(out / "summary.json");
  EXPECT_EQ(j["vertices"]["failed"], 0);
  EXPECT_EQ(j["vertices"]["unmapped"], 0);
  EXPECT_EQ(j["vertices"]["tir"], 0);
  EXPECT_EQ(s.mapped, j["vertices"]["total"].get<int>());
  // One path for every vertex, whichever of the coincident glass and water
  // surfaces is reported: nothing torn, and the view agrees.
  EXPECT_EQ(j["faces"]["torn"], 0);
  // So it stays as closed as the target: castable without a wrap.
  EXPECT_TRUE(j["faces"]["target_closed"].get<bool>());
  EXPECT_TRUE(j["faces"]["closed"].get<bool>());
  EXPECT_EQ(j["faces"]["border_edges"], 0);
  EXPECT_EQ(j["faces"]["border_loops"], 0);
  EXPECT_EQ(j["faces"]["non_manifold_edges"], 0);
  EXPECT_GE(s.agreement, 0.97) << s.agreement;
  EXPECT_LT(s.error_px_median, 0.1);
  // The jar's focus mirrors the image: the whole surface is turned outward.
  const mesh::TriMesh sculpture = mesh::LoadMesh(out / "sculpture.ply");
  EXPECT_GT(mesh::SignedVolume(sculpture.V, sculpture.F), 0);
  fs::remove_all(out);
}

TEST(Sculpt, DomeExampleRuns) {
  const fs::path out = test_support::AbsentOutputDir("sculpt", "dome");
  const SculptSummary s = RunSculpt(ExampleInstallation("dome"), out, {.width = 256, .height = 256, .quiet = true});
  EXPECT_GT(s.mapped, 0);
  EXPECT_LT(s.error_px_median, 1.0);
  fs::remove_all(out);
}

TEST(Sculpt, ViewerInsideAGlassSphereIsRefusedAndNothingIsWritten) {
  const fs::path dir = test_support::AbsentOutputDir("sculpt", "inside");
  fs::create_directories(dir);
  std::ofstream(dir / "installation.json") << R"({
    "viewer": { "eye": [0, 0, 0], "look_at": [0, 1, 0] },
    "sculpture": { "shape": { "type": "torus_knot" }, "transform": { "translate": [0, 300, 0], "scale": 20 } },
    "optics": [{ "name": "ball", "material": "dielectric", "ior": 1.5, "shape": { "type": "sphere", "radius": 100 } }]
  })";
  try {
    RunSculpt(dir / "installation.json", dir / "out", {.quiet = true});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("viewer.eye is inside optical element \"ball\""), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);  // only the installation: no staging folder left
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::optics
