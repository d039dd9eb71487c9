// `anamorph optimize`: the installation writer, the moves, the energy and
// the whole search on the bundled occluded example.
#include "anamorph/optics/optimize.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/installation_moves.h"
#include "anamorph/optics/optimize_defaults.h"
#include "anamorph/optics/sculpt.h"

#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

using test_support::ExampleInstallation;
using test_support::ReadJsonFile;

TEST(InstallationWriter, WritesWhatTheReaderReadsBack) {
  for (const std::string name : {"dome", "glass-spheres", "sphere-mirror", "occluded"}) {
    const Installation a = LoadInstallation(ExampleInstallation(name));
    const fs::path elsewhere = test_support::AbsentOutputDir("optimize", "writer_" + name);
    const std::string text = InstallationToJson(a, elsewhere);
    const Installation b = ParseInstallation(text, elsewhere / "installation.json");
    EXPECT_EQ(InstallationToJson(b, elsewhere), text) << name;
    EXPECT_EQ(b.viewer.eye, a.viewer.eye) << name;
    EXPECT_EQ(b.sculpture.placement.translate, a.sculpture.placement.translate) << name;
    ASSERT_EQ(b.optics.size(), a.optics.size()) << name;
    // Mesh files written relative to the new folder still name the same files.
    for (size_t i = 0; i < a.optics.size(); ++i) {
      if (!a.optics[i].mesh.empty()) {
        EXPECT_TRUE(fs::equivalent(a.optics[i].mesh, b.optics[i].mesh)) << name;
      }
    }
    EXPECT_EQ(b.deformation.delta.has_value(), a.deformation.delta.has_value()) << name;
  }
}

TEST(InstallationMoves, TurnsTheSculptureAboutItsCentreAndMovesTheViewerRigidly) {
  const Installation base = LoadInstallation(ExampleInstallation("occluded"));
  const mesh::TriMesh local = LoadLocalSculpture(base);
  const Eigen::Vector3d centre = mesh::BoundingBox(local.V).center();
  const InstallationMoves moves(base, centre, 0.6);
  Eigen::VectorXd x = moves.Start();
  int rz = -1, vx = -1;
  for (int i = 0; i < static_cast<int>(moves.parameters().size()); ++i) {
    if (moves.parameters()[i].name == "sculpture.rotate_deg.z") rz = i;
    if (moves.parameters()[i].name == "viewer.translate_mm.x") vx = i;
  }
  ASSERT_GE(rz, 0);
  ASSERT_GE(vx, 0);
  x[rz] = 12;
  x[vx] = -40;
  const Installation moved = moves.Apply(x);
  const Eigen::Vector3d before = base.sculpture.placement.WorldFromLocal() * centre;
  const Eigen::Vector3d after = moved.sculpture.placement.WorldFromLocal() * centre;
  EXPECT_LT((after - before).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(moved.sculpture.placement.rotate_deg.z(), base.sculpture.placement.rotate_deg.z() + 12);
  EXPECT_EQ(moved.viewer.eye - base.viewer.eye, Eigen::Vector3d(-40, 0, 0));
  EXPECT_EQ(moved.viewer.look_at - base.viewer.look_at, Eigen::Vector3d(-40, 0, 0));
  ASSERT_EQ(moves.Changes(x).size(), 2u);
  // Parameters the installation does not free are absent: the optics stay.
  for (const SearchParameter& p : moves.parameters()) EXPECT_EQ(p.name.find("optics."), std::string::npos) << p.name;
}

TEST(ArtifactEnergy, AgreesWithSculpt) {
  const Installation base = LoadInstallation(ExampleInstallation("occluded"));
  const Evaluation e = ArtifactEnergy(base).Evaluate(base);
  const SculptResult s = ComputeSculpt(base, {.quiet = true});
  EXPECT_EQ(e.R, s.artifacts.R);
  EXPECT_EQ(e.O, s.artifacts.O);
  EXPECT_EQ(e.P, s.artifacts.P);
  EXPECT_DOUBLE_EQ(e.E, s.artifacts.E);
  EXPECT_EQ(e.mapped, s.deformed.mapped);
}

TEST(ConstraintViolation, NamesTheConstraintAndGrowsWithTheExcess) {
  Evaluation e;
  e.mapped = 100;
  e.intended_pixels = 500;
  e.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 100));
  EnergyConstraints c;
  c.min_mapped = 100;
  c.min_intended_pixels = 400;
  c.workspace = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(90, 200, 200));
  std::string why;
  const double small = ConstraintViolation(e, c, &why);
  EXPECT_GT(small, 0);
  EXPECT_NE(why.find("workspace"), std::string::npos) << why;
  c.workspace->max().x() = 50;
  EXPECT_GT(ConstraintViolation(e, c), small);
  c.workspace->max().x() = 200;
  EXPECT_EQ(ConstraintViolation(e, c), 0);
  c.max_size_mm = 80;
  why.clear();
  EXPECT_GT(ConstraintViolation(e, c, &why), 0);
  EXPECT_NE(why.find("max_size_mm"), std::string::npos) << why;
}

// The studio shows these messages: lengths to 0.1 mm, not to the last digit of a double.
TEST(ConstraintViolation, SaysLengthsToATenthOfAMillimetre) {
  Evaluation e;
  e.mapped = 100;
  e.intended_pixels = 500;
  e.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100.04, 100, 100));
  EnergyConstraints c;
  c.workspace = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(75.62779858, 200, 200));
  std::string why;
  ConstraintViolation(e, c, &why);
  EXPECT_EQ(why, "the deformed sculpture leaves the workspace box by 24.4 mm");
  c.workspace.reset();
  c.max_size_mm = 80;
  why.clear();
  ConstraintViolation(e, c, &why);
  EXPECT_EQ(why, "the deformed sculpture is 100 mm long (max_size_mm 80)");
}

TEST(Optimize, HalvesTheEnergyOfTheOccludedExampleInsideTheWorkspace) {
  const fs::path out = test_support::AbsentOutputDir("optimize", "occluded");
  OptimizeOptions options;
  options.quiet = true;
  const OptimizeSummary s = RunOptimize(ExampleInstallation("occluded"), out, options);
  EXPECT_GT(s.E_before, 100);
  EXPECT_LE(s.E_after, 0.5 * s.E_before);
  const nlohmann::json report = ReadJsonFile(out / "optimize.json");
  EXPECT_DOUBLE_EQ(report["E_before"].get<double>(), s.E_before);
  EXPECT_DOUBLE_EQ(report["E_after"].get<double>(), s.E_after);
  EXPECT_LE(report["evaluations"].get<int>(), 120);
  EXPECT_GT(report["history"].size(), 3u);
  EXPECT_FALSE(report["changed"].empty());
  for (const char* key : {"R", "O", "P", "E"}) {
    EXPECT_TRUE(report["before"].contains(key));
    EXPECT_TRUE(report["after"].contains(key));
  }
  // The improved installation reads back, and its deformed sculpture fits the workspace.
  const Installation improved = LoadInstallation(out / "installation.json");
  ASSERT_TRUE(improved.optimize.workspace);
  const Eigen::AlignedBox3d box = mesh::BoundingBox(mesh::LoadMesh(out / "sculpture.ply").V);
  EXPECT_TRUE(improved.optimize.workspace->contains(box)) << box.min().transpose() << " / " << box.max().transpose();
  // The sculpt outputs beside it report the same energy.
  const nlohmann::json summary = ReadJsonFile(out / "summary.json");
  EXPECT_DOUBLE_EQ(summary["artifacts"]["E"].get<double>(), s.E_after);
  for (const char* file : {"optimize_plot.png", "view_artifacts.png", "side_view.png", "sculpture.ply"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
}

TEST(Optimize, IsDeterministicForASeed) {
  OptimizeOptions options;
  options.quiet = true;
  options.budget = 30;
  options.width = options.height = 96;
  const fs::path a = test_support::AbsentOutputDir("optimize", "seed_a"), b = test_support::AbsentOutputDir("optimize", "seed_b");
  const OptimizeSummary sa = RunOptimize(ExampleInstallation("occluded"), a, options);
  const OptimizeSummary sb = RunOptimize(ExampleInstallation("occluded"), b, options);
  EXPECT_EQ(sa.E_after, sb.E_after);
  EXPECT_EQ(ReadJsonFile(a / "optimize.json")["changed"], ReadJsonFile(b / "optimize.json")["changed"]);
  EXPECT_EQ(ReadJsonFile(a / "optimize.json")["history"], ReadJsonFile(b / "optimize.json")["history"]);
}

// E averaged over optimize.zone's eyes, for the installation a run wrote.
double ZoneEnergyOf(const fs::path& installation, int size) {
  Installation inst = LoadInstallation(installation);
  inst.optimize.zone = {};
  inst.optimize.zone.enabled = true;
  const ArtifactEnergy energy(inst, size, size);
  const Evaluation e = energy.Evaluate(inst);
  EXPECT_EQ(e.zone_eyes, 9);
  return e.E_zone;
}

TEST(Optimize, ZoneAveragedEIsAnOptionAndChangesWhatIsOptimised) {
  // sphere-mirror reads right from its design eye (E 0) whatever delta and
  // mu are; from eyes around it their choice matters.
  const fs::path dir = test_support::EmptyOutputDir("optimize", "zone_files");
  std::string text = test_support::ReadTextFile(ExampleInstallation("sphere-mirror"));
  const size_t end = text.rfind('}');
  const auto write = [&](const std::string& name, const std::string& optimize) {
    std::ofstream(dir / name) << text.substr(0, end) << ", \"optimize\": " << optimize << "\n}\n";
    return dir / name;
  };
  const fs::path single = write("single.json", R"({ "budget": 24 })");
  const fs::path zone = write("zone.json", R"({ "budget": 24, "zone": { "half_extent_mm": [150, 100, 0], "points": [3, 3, 1] } })");
  EXPECT_TRUE(LoadInstallation(zone).optimize.zone.enabled);
  EXPECT_FALSE(LoadInstallation(single).optimize.zone.enabled);

  OptimizeOptions options;
  options.quiet = true;
  options.width = options.height = 64;
  const fs::path a = test_support::AbsentOutputDir("optimize", "zone_single"), b = test_support::AbsentOutputDir("optimize", "zone_zone");
  RunOptimize(single, a, options);
  const OptimizeSummary z = RunOptimize(zone, b, options);
  const nlohmann::json report = ReadJsonFile(b / "optimize.json");
  EXPECT_EQ(report["objective"], "E averaged over optimize.zone");
  EXPECT_EQ(report["zone"]["eyes"], 9);
  EXPECT_EQ(ReadJsonFile(a / "optimize.json")["objective"], "E at the design eye");
  EXPECT_LT(z.E_zone_after, z.E_zone_before);  // the zone's E fell: that is what was searched
  // The zone-averaged optimum is at least as good from the zone as the single-eye one.
  const double from_single = ZoneEnergyOf(a / "installation.json", 64), from_zone = ZoneEnergyOf(b / "installation.json", 64);
  EXPECT_LE(from_zone, from_single);
  EXPECT_NEAR(from_zone, z.E_zone_after, 1e-9);
  // The written installation keeps the zone option.
  EXPECT_TRUE(LoadInstallation(b / "installation.json").optimize.zone.enabled);
}

TEST(Optimize, AnImpossibleWorkspaceIsReportedAndNothingIsWritten) {
  const fs::path dir = test_support::AbsentOutputDir("optimize", "impossible_in");
  fs::create_directories(dir);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(ExampleInstallation("occluded")), nullptr, true, true);
  j["optimize"]["workspace"] = {{"min", {5000, 5000, 5000}}, {"max", {5001, 5001, 5001}}};
  std::ofstream(dir / "installation.json") << j.dump(2);
  const fs::path out = test_support::AbsentOutputDir("optimize", "impossible_out");
  OptimizeOptions options;
  options.quiet = true;
  options.budget = 8;
  options.width = options.height = 64;
  try {
    RunOptimize(dir / "installation.json", out, options);
    FAIL() << "an impossible workspace was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("workspace"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(OptimizeSpec, BadLimitsNameTheKey) {
  const fs::path dir = test_support::AbsentOutputDir("optimize", "bad_spec");
  fs::create_directories(dir);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(ExampleInstallation("occluded")), nullptr, true, true);
  const auto expect_error = [&](const nlohmann::json& optimize, const std::string& needle) {
    j["optimize"] = optimize;
    std::ofstream(dir / "installation.json") << j.dump(2);
    try {
      LoadInstallation(dir / "installation.json");
      ADD_FAILURE() << "accepted " << optimize.dump();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error({{"delta", {2.0, 1.0}}}, "optimize.delta");
  expect_error({{"mu", {1.0}}}, "optimize.mu");
  expect_error({{"sculpture", {{"rotate_deg", -5}}}}, "sculpture.rotate_deg");
  expect_error({{"budget", 0}}, "optimize.budget");
  expect_error({{"workspace", {{"min", {0, 0, 0}}, {"max", {1, -1, 1}}}}}, "optimize.workspace");
  expect_error({{"speed", 3}}, "speed");
  expect_error({{"sculpture", {{"depth_mm", -1}}}}, "sculpture.depth_mm");
}

Eigen::AlignedBox3d OpticsBox(const Installation& inst) {
  Eigen::AlignedBox3d box;
  for (const OpticalElement& e : BuildOpticalElements(inst)) box.extend(mesh::BoundingBox(e.mesh.V));
  return box;
}

TEST(OptimizeDefaults, AGlassPieceWithoutAKeySearchesDepthRotationAndEyeHeightOnAPlinthBehindIt) {
  const Installation glass = LoadInstallation(ExampleInstallation("glass-spheres"));
  ASSERT_FALSE(glass.optimize.given);
  ASSERT_TRUE(IsRefractive(glass));
  const Eigen::AlignedBox3d optics = OpticsBox(glass), target = mesh::BoundingBox(BuildTargetSculpture(glass).V);
  const OptimizeSpec spec = EffectiveOptimizeSpec(glass, optics, target);
  // The target (front at y ~ 200) may come to within a tenth of its gap of the spheres (back at y = 70).
  EXPECT_GT(spec.sculpture_depth_mm, 90);
  EXPECT_LT(spec.sculpture_depth_mm, 0.9 * (target.min().y() - optics.max().y()) + 1e-9);
  EXPECT_EQ(spec.sculpture.rotate_deg, Eigen::Vector3d::Constant(30));
  EXPECT_EQ(spec.sculpture.translate_mm, Eigen::Vector3d::Zero());
  EXPECT_EQ(spec.viewer_translate_mm, Eigen::Vector3d(0, 0, 70));  // half the spheres' height
  ASSERT_TRUE(spec.workspace);
  EXPECT_DOUBLE_EQ(spec.workspace->min().y(), 0);  // behind the spheres' centres, away from the eye
  EXPECT_GT(spec.workspace->max().y(), 1000);
  EXPECT_DOUBLE_EQ(spec.workspace->min().x(), optics.min().x() - optics.sizes().x());
  EXPECT_EQ(spec.budget, glass.optimize.budget);
  const InstallationMoves moves(glass, mesh::BoundingBox(LoadLocalSculpture(glass).V).center(), 0.5);
  std::vector<std::string> names;
  for (const SearchParameter& p : moves.parameters()) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"delta", "mu"}));  // the file's own spec: no moves
  Installation with_defaults = glass;
  with_defaults.optimize = spec;
  names.clear();
  const InstallationMoves refractive_moves(with_defaults, Eigen::Vector3d::Zero(), 0.5);
  for (const SearchParameter& p : refractive_moves.parameters()) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"delta", "mu", "viewer.translate_mm.z", "sculpture.depth_mm",
                                             "sculpture.rotate_deg.x", "sculpture.rotate_deg.y",
                                             "sculpture.rotate_deg.z"}));
  // A mirror piece, or a glass piece whose file has an "optimize" key, keeps its own spec.
  const Installation mirror = LoadInstallation(ExampleInstallation("sphere-mirror"));
  EXPECT_FALSE(IsRefractive(mirror));
  EXPECT_EQ(EffectiveOptimizeSpec(mirror, OpticsBox(mirror), target).sculpture_depth_mm, 0);
  EXPECT_FALSE(EffectiveOptimizeSpec(mirror, OpticsBox(mirror), target).workspace);
  // With stereo placement the target's depth is free, as far as it lies
  // behind the optics' surface on its line of sight (the box's front if unknown).
  Installation stereo = mirror;
  stereo.deformation.placement = VertexPlacement::kStereo;
  const Eigen::AlignedBox3d knot = mesh::BoundingBox(BuildTargetSculpture(stereo).V);
  const double distance = (knot.center() - stereo.viewer.eye).norm();
  const OptimizeSpec stereo_spec = EffectiveOptimizeSpec(stereo, OpticsBox(stereo), knot, distance - 124);
  EXPECT_NEAR(stereo_spec.sculpture_depth_mm, 124, 1e-9);
  const Eigen::Vector3d sight = (knot.center() - stereo.viewer.eye) / distance;
  double front = INFINITY;
  for (int k = 0; k < 8; ++k) {
    front = std::min(front, (OpticsBox(stereo).corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - stereo.viewer.eye).dot(sight));
  }
  EXPECT_NEAR(EffectiveOptimizeSpec(stereo, OpticsBox(stereo), knot).sculpture_depth_mm, distance - front, 1e-9);
  EXPECT_FALSE(stereo_spec.workspace);
  EXPECT_EQ(stereo_spec.sculpture.rotate_deg, Eigen::Vector3d::Zero());
  Installation keyed = glass;
  keyed.optimize.given = true;
  EXPECT_EQ(EffectiveOptimizeSpec(keyed, optics, target).sculpture_depth_mm, 0);
}

TEST(InstallationMoves, DepthMovesTheSculptureAlongTheLineOfSight) {
  Installation base = LoadInstallation(ExampleInstallation("glass-spheres"));
  base.optimize.sculpture_depth_mm = 100;
  const Eigen::Vector3d centre = mesh::BoundingBox(LoadLocalSculpture(base).V).center();
  const InstallationMoves moves(base, centre, 0.5);
  ASSERT_EQ(moves.parameters()[2].name, "sculpture.depth_mm");
  EXPECT_EQ(moves.parameters()[2].min, -100);
  Eigen::VectorXd x = moves.Start();
  x[2] = -60;
  const Installation moved = moves.Apply(x);
  const Eigen::Vector3d eye = base.viewer.eye;
  const Eigen::Vector3d before = base.sculpture.placement.WorldFromLocal() * centre - eye;
  const Eigen::Vector3d after = moved.sculpture.placement.WorldFromLocal() * centre - eye;
  EXPECT_NEAR(after.norm(), before.norm() - 60, 1e-9);
  EXPECT_LT(after.normalized().cross(before.normalized()).norm(), 1e-12);  // same direction from the eye
  EXPECT_EQ(moved.viewer.eye, base.viewer.eye);
}

TEST(InstallationWriter, NoOptimizeKeyInNoKeyOutAndTheDepthLimitReadsBack) {
  const fs::path elsewhere = test_support::AbsentOutputDir("optimize", "writer_keys");
  Installation glass = LoadInstallation(ExampleInstallation("glass-spheres"));
  EXPECT_FALSE(nlohmann::json::parse(InstallationToJson(glass, elsewhere)).contains("optimize"));
  glass.optimize.given = true;
  glass.optimize.sculpture_depth_mm = 42;
  const Installation back = ParseInstallation(InstallationToJson(glass, elsewhere), elsewhere / "installation.json");
  EXPECT_TRUE(back.optimize.given);
  EXPECT_EQ(back.optimize.sculpture_depth_mm, 42);
}

// Issue figure: glass-spheres agrees over the whole view (no mask) after a
// search of the refractive placements alone. Small render and budget: the
// deciding move (the sculpture nearer the glass) is polled first.
TEST(Optimize, GlassSpheresWithoutAKeyReachesNinetyPercentAgreement) {
  OptimizeOptions options;
  options.quiet = true;
  options.budget = 60;
  options.width = options.height = 128;
  const Installation as_read = LoadInstallation(ExampleInstallation("glass-spheres"));
  SculptOptions sculpt;
  sculpt.quiet = true;
  sculpt.width = sculpt.height = 128;
  const double before = ComputeSculpt(as_read, sculpt).stats.agreement;
  const fs::path out = test_support::AbsentOutputDir("optimize", "glass_spheres");
  const OptimizeSummary s = RunOptimize(ExampleInstallation("glass-spheres"), out, options);
  EXPECT_LT(s.E_after, s.E_before);
  const nlohmann::json summary = ReadJsonFile(out / "summary.json");
  const double after = summary["verification"]["agreement"].get<double>();
  EXPECT_LT(before, 0.87);
  EXPECT_GE(after, 0.9);
  const nlohmann::json report = ReadJsonFile(out / "optimize.json");
  bool moved_nearer = false;
  for (const auto& c : report["changed"]) {
    if (c["name"] == "sculpture.depth_mm" && c["to"].get<double>() < -50) moved_nearer = true;
  }
  EXPECT_TRUE(moved_nearer) << report["changed"].dump();
  // The deformed sculpture stays on the plinth behind the spheres, and the
  // written installation carries no optimize key, as read.
  const Eigen::AlignedBox3d box = mesh::BoundingBox(mesh::LoadMesh(out / "sculpture.ply").V);
  EXPECT_GT(box.min().y(), 0);
  const Installation improved = LoadInstallation(out / "installation.json");
  EXPECT_FALSE(improved.optimize.given);
}

// Stereo placement on sphere-mirror: the knot deep inside the ball is out of
// the realisable volume, so every pixel is a disparity artifact (D). With
// the sculpture's depth along the line of sight as a move (the option),
// optimize takes it towards the ball's surface, into the volume: D falls.
TEST(Optimize, StereoPlacementMovesTheTargetIntoTheRealisableVolumeWithoutAnOptimizeKey) {
  std::ifstream in(ExampleInstallation("sphere-mirror"));
  nlohmann::json inst = nlohmann::json::parse(in, nullptr, true, true);
  inst["deformation"]["placement"] = "stereo";  // and no optimize key: the stereo defaults free the depth
  ASSERT_FALSE(inst.contains("optimize"));
  const std::filesystem::path dir = test_support::EmptyOutputDir("optimize", "stereo_depth");
  std::ofstream(dir / "installation.json") << inst.dump(2);
  OptimizeOptions options;
  options.width = options.height = 64;
  options.budget = 24;
  options.quiet = true;
  const OptimizeSummary s = RunOptimize(dir / "installation.json", dir / "out", options);
  const nlohmann::json report = nlohmann::json::parse(s.json);
  const int before = report["before"]["D"], after = report["after"]["D"];
  std::printf("stereo, depth free: D %d -> %d, E %.1f -> %.1f\n", before, after, s.E_before, s.E_after);
  EXPECT_GT(before, 0);
  EXPECT_EQ(report["before"]["E"].get<double>(), before);  // nothing but disparity at the start
  EXPECT_LT(after, before / 2);
  EXPECT_LT(s.E_after, s.E_before);
}

}  // namespace
}  // namespace anamorph::optics
