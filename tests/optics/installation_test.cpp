#include "anamorph/optics/installation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

class InstallationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::EmptyOutputDir("installation", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "meshes");
    mesh::SaveMesh(dir_ / "meshes" / "ball.ply", mesh::MakeIcosphere(3, 50));
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A valid installation with one line replaced or added.
  fs::path Write(const std::string& viewer, const std::string& optics, const std::string& extra = "") {
    const fs::path path = dir_ / "installation.json";
    std::ofstream(path) << "// test installation\n{\n  \"viewer\": " << viewer << ",\n"
                        << "  \"sculpture\": { \"shape\": { \"type\": \"torus_knot\" }, \"transform\": { \"translate\": [0, 300, 0], \"scale\": 20 } },\n"
                        << "  \"optics\": " << optics << extra << "\n}\n";
    return path;
  }
  std::string ErrorOf(const fs::path& path) {
    try {
      const Installation inst = LoadInstallation(path);
      BuildOpticalElements(inst);
      BuildTargetSculpture(inst);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  const std::string viewer_ = R"({ "eye": [0, -800, 0], "look_at": [0, 0, 0], "fov_deg": 30 })";
  const std::string mirror_ = R"([{ "name": "ball", "material": "mirror", "mesh": "meshes/ball.ply" }])";
  fs::path dir_;
};

TEST_F(InstallationTest, ReadsEveryPartAndResolvesPathsAgainstItsFolder) {
  const fs::path path = Write(viewer_, R"([
    { "name": "ball", "material": "mirror", "mesh": "meshes/ball.ply", "transform": { "translate": [1, 2, 3] } },
    { "name": "lens", "material": "dielectric", "ior": 1.33, "shape": { "type": "cylinder", "radius": 30, "height": 60 }, "trace": "mesh" }
  ])", R"(, "deformation": { "delta": 0.6, "mu": 1.5, "max_bounces": 6, "smoothing": false, "unmapped": "drop" },
        "render": { "width": 300, "height": 200 })");
  const Installation inst = LoadInstallation(path);
  EXPECT_EQ(inst.viewer.eye, Eigen::Vector3d(0, -800, 0));
  EXPECT_EQ(inst.viewer.width, 300);
  ASSERT_EQ(inst.optics.size(), 2u);
  EXPECT_EQ(inst.optics[0].mesh, dir_ / "meshes/ball.ply");
  EXPECT_FALSE(inst.optics[1].analytic);
  EXPECT_DOUBLE_EQ(*inst.deformation.delta, 0.6);
  EXPECT_EQ(inst.deformation.unmapped, UnmappedPolicy::kDrop);
  EXPECT_EQ(inst.trace.max_bounces, 6);
  const auto elements = BuildOpticalElements(inst);
  EXPECT_NEAR(elements[0].mesh.V.colwise().mean()(1), 2.0, 1e-6);
  EXPECT_TRUE(elements[1].closed);
  EXPECT_EQ(BuildTargetSculpture(inst).NumVertices(), 600 * 40);
}

TEST_F(InstallationTest, EveryMistakeIsNamed) {
  EXPECT_EQ(ErrorOf(Write(viewer_, mirror_)), "");
  // A whole number beyond int is refused, not wrapped (4294967302 would become 6).
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "max_bounces": 4294967302 })"))
                .find("deformation.max_bounces = 4294967302: must be a whole number from"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformaton": {})")).find("unknown key \"deformaton\""), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, R"([{ "name": "b", "material": "mirror", "mesh": "meshes/nope.ply" }])"))
                .find("optics[0].mesh = \"meshes/nope.ply\": file"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(R"({ "eye": [0, -800], "look_at": [0, 0, 0] })", mirror_)).find("viewer.eye"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(R"({ "eye": "here", "look_at": [0, 0, 0] })", mirror_)).find("viewer.eye = \"here\""), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "mu": 1e999 })")).find("line 5: \"mu\" = 1e999 is not a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, R"([{ "name": "g", "material": "dielectric", "ior": 0.5, "shape": { "type": "sphere", "radius": 5 } }])"))
                .find("optics[0].ior = 0.5: must be in [1, 5)"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, R"([{ "name": "g", "material": "dielectric", "ior": 1.5, "shape": { "type": "disk", "radius": 5 } }])"))
                .find("must bound a volume"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, R"([{ "name": "g", "material": "glass", "shape": { "type": "disk", "radius": 5 } }])"))
                .find("optics[0].material = \"glass\""), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, R"([])")).find("optics = []: must be a non-empty array"), std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "delta": "big" })")).find("delta = \"big\""), std::string::npos);
  std::ofstream(dir_ / "meshes" / "empty.ply") << "";
  EXPECT_NE(ErrorOf(Write(viewer_, R"([{ "name": "b", "material": "mirror", "mesh": "meshes/empty.ply" }])")).find("is empty"),
            std::string::npos);
  std::ofstream(dir_ / "broken.json") << "{ \"viewer\": ";
  EXPECT_NE(ErrorOf(dir_ / "broken.json").find("is not valid JSON"), std::string::npos);
}

TEST_F(InstallationTest, StereoPlacementIsReadCheckedAndWrittenBack) {
  const fs::path path =
      Write(viewer_, mirror_, R"(, "deformation": { "placement": "stereo", "ipd_mm": 60, "stereo_blend": 0.5 })");
  const Installation inst = LoadInstallation(path);
  EXPECT_EQ(inst.deformation.placement, VertexPlacement::kStereo);
  EXPECT_EQ(inst.deformation.ipd_mm, 60);
  EXPECT_EQ(inst.deformation.stereo_blend, 0.5);
  const Installation again = ParseInstallation(InstallationToJson(inst, dir_), path);
  EXPECT_EQ(again.deformation.placement, VertexPlacement::kStereo);
  EXPECT_EQ(again.deformation.ipd_mm, 60);
  EXPECT_EQ(again.deformation.stereo_blend, 0.5);
  EXPECT_EQ(LoadInstallation(Write(viewer_, mirror_)).deformation.placement, VertexPlacement::kDelta);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "placement": "both" })")).find("deformation.placement = \"both\": must be"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "ipd_mm": 0 })")).find("deformation.ipd_mm = 0: must be in (0, 500]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "deformation": { "stereo_blend": 2 })")).find("deformation.stereo_blend = 2: must be in [0, 1]"),
            std::string::npos);
}

// The largest distance of a vertex of the traced element from its centre:
// which sphere was traced.
double TracedRadius(const Installation& inst) {
  const mesh::TriMesh m = BuildOpticalElements(inst).at(0).mesh;
  return m.V.rowwise().norm().maxCoeff();
}

TEST_F(InstallationTest, ViewingZoneIsOnByDefaultReadCheckedAndWrittenBack) {
  const Installation plain = LoadInstallation(Write(viewer_, mirror_));
  EXPECT_TRUE(plain.viewing_zone.enabled);
  EXPECT_EQ(plain.viewing_zone.grid.half_extent_mm, Eigen::Vector3d(150, 100, 300));
  EXPECT_EQ(plain.viewing_zone.grid.points, Eigen::Vector3i(5, 5, 3));
  EXPECT_FALSE(plain.optimize.zone.enabled);
  // The defaults are not written back; a changed zone is.
  EXPECT_EQ(InstallationToJson(plain, dir_).find("viewing_zone"), std::string::npos);
  const fs::path path = Write(viewer_, mirror_, R"(, "viewing_zone": { "half_extent_mm": [100, 50, 0], "points": [7, 3, 1],
      "width": 96, "height": 64, "floor_z_mm": -900 }, "optimize": { "zone": { "points": [3, 1, 1] } })");
  const Installation inst = LoadInstallation(path);
  EXPECT_TRUE(inst.viewing_zone.enabled);
  EXPECT_EQ(inst.viewing_zone.grid.half_extent_mm, Eigen::Vector3d(100, 50, 0));
  EXPECT_EQ(inst.viewing_zone.grid.points, Eigen::Vector3i(7, 3, 1));
  EXPECT_EQ(inst.viewing_zone.width, 96);
  EXPECT_EQ(inst.viewing_zone.floor_z_mm, -900);
  EXPECT_TRUE(inst.optimize.zone.enabled);  // a "zone" key turns it on unless it says "enabled": false
  EXPECT_EQ(inst.optimize.zone.grid.points, Eigen::Vector3i(3, 1, 1));
  EXPECT_EQ(inst.optimize.zone.grid.half_extent_mm, Eigen::Vector3d(150, 100, 300));
  const Installation again = ParseInstallation(InstallationToJson(inst, dir_), path);
  EXPECT_EQ(again.viewing_zone, inst.viewing_zone);
  EXPECT_EQ(again.optimize.zone, inst.optimize.zone);
  EXPECT_FALSE(LoadInstallation(Write(viewer_, mirror_, R"(, "viewing_zone": { "enabled": false })")).viewing_zone.enabled);
  EXPECT_EQ(ErrorOf(Write(viewer_, mirror_, R"(, "viewing_zone": { "points": [5, 4, 3] })")),
            "installation.json.viewing_zone.points = [5, 4, 3]: the vertical count must be odd and in 1..31, so the design "
            "eye is the centre point");
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "viewing_zone": { "points": [5, 5] })"))
                .find("installation.json.viewing_zone.points = [5,5]: must be three whole numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Write(viewer_, mirror_, R"(, "viewing_zone": { "grid": 5 })")).find("viewing_zone: unknown key \"grid\""),
            std::string::npos);
  EXPECT_EQ(ErrorOf(Write(viewer_, mirror_, R"(, "optimize": { "zone": { "half_extent_mm": [-5, 0, 0] } })")),
            "installation.json.optimize.zone.half_extent_mm = [-5, 0, 0]: the horizontal half extent must be in [0, 10000] "
            "mm (0 keeps the eye on that axis)");
}

TEST_F(InstallationTest, PredictedMeshStandsInUntilTheMeshExistsAndSaysSo) {
  mesh::SaveMesh(dir_ / "meshes" / "predicted.ply", mesh::MakeIcosphere(3, 40));
  const fs::path path = Write(viewer_, R"([{ "name": "dome", "material": "mirror", "mesh": "scan/mirror.ply",
                                             "predicted_mesh": "meshes/predicted.ply" }])");
  const Installation predicted = LoadInstallation(path);
  ASSERT_EQ(predicted.optics.size(), 1u);
  const ElementSpec& e = predicted.optics[0];
  EXPECT_TRUE(e.predicted);
  EXPECT_EQ(e.mesh, dir_ / "scan/mirror.ply");  // what the file names, not replaced
  EXPECT_EQ(e.predicted_mesh, dir_ / "meshes/predicted.ply");
  EXPECT_EQ(e.TracedMesh(), e.predicted_mesh);
  ASSERT_EQ(PredictedOptics(predicted).size(), 1u);
  EXPECT_EQ(PredictedOptics(predicted)[0]->name, "dome");
  EXPECT_NEAR(TracedRadius(predicted), 40, 1e-3);

  // Written back as it was read: the stand-in never becomes the mesh.
  const Installation again = ParseInstallation(InstallationToJson(predicted, dir_), path);
  EXPECT_TRUE(again.optics[0].predicted);
  EXPECT_EQ(again.optics[0].mesh, e.mesh);
  EXPECT_EQ(again.optics[0].predicted_mesh, e.predicted_mesh);

  // Once the mesh exists it is traced, and nothing is predicted any more.
  fs::create_directories(dir_ / "scan");
  mesh::SaveMesh(dir_ / "scan" / "mirror.ply", mesh::MakeIcosphere(3, 50));
  const Installation scanned = LoadInstallation(path);
  EXPECT_FALSE(scanned.optics[0].predicted);
  EXPECT_EQ(scanned.optics[0].TracedMesh(), dir_ / "scan/mirror.ply");
  EXPECT_TRUE(PredictedOptics(scanned).empty());
  EXPECT_NEAR(TracedRadius(scanned), 50, 1e-3);
  EXPECT_NE(InstallationToJson(scanned, dir_).find("\"predicted_mesh\": \"meshes/predicted.ply\""), std::string::npos);
}

TEST_F(InstallationTest, APredictedMeshMissingTooIsNamedWithTheMesh) {
  const std::string both_missing = ErrorOf(Write(viewer_, R"([{ "name": "dome", "material": "mirror",
      "mesh": "scan/mirror.ply", "predicted_mesh": "press/predicted_dome.ply" }])"));
  EXPECT_NE(both_missing.find("optics[0].mesh = \"scan/mirror.ply\": file"), std::string::npos) << both_missing;
  EXPECT_NE(both_missing.find("neither does its stand-in \"predicted_mesh\": \"press/predicted_dome.ply\""),
            std::string::npos)
      << both_missing;
  EXPECT_NE(both_missing.find("press.json"), std::string::npos) << both_missing;
  const std::string with_shape = ErrorOf(Write(viewer_, R"([{ "name": "b", "material": "mirror",
      "shape": { "type": "sphere", "radius": 5 }, "predicted_mesh": "meshes/ball.ply" }])"));
  EXPECT_NE(with_shape.find("optics[0].predicted_mesh"), std::string::npos) << with_shape;
  EXPECT_NE(with_shape.find("a built-in \"shape\" needs none"), std::string::npos) << with_shape;
}

}  // namespace
}  // namespace anamorph::optics
