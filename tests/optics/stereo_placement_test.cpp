// Stereo placement: where both eyes' rays meet, checked against what optics
// says the answer is (the mirror image; the mirror equation's real image),
// and the vertices no position serves reported, not placed silently.
#include "anamorph/optics/stereo_placement.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <algorithm>
#include <cstdio>

#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/mesh/transform.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/installation.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/view_images.h"
#include "test_scenes.h"
#include "test_support.h"

namespace anamorph::optics {
namespace {

namespace fs = std::filesystem;

CameraSpec Viewer(const Eigen::Vector3d& eye) {
  CameraSpec v;
  v.eye = eye;
  v.look_at = Eigen::Vector3d(eye.x(), 0, eye.z());
  return v;
}

DeformResult PlaceStereo(const OpticsScene& scene, const CameraSpec& viewer, const mesh::TriMesh& target, DeformOptions options,
                         StereoPlacement* stereo) {
  options.placement = VertexPlacement::kStereo;
  const VertexPaths paths = TraceVertexPaths(scene, viewer.eye, target, {});
  *stereo = PlaceForBothEyes(scene, viewer, options.ipd_mm, target, paths, {});
  return PlaceDeformedVertices(target, paths, options, nullptr, viewer.eye, stereo);
}

TEST(StereoPlacement, EyesSitAcrossTheViewOnTheViewersHorizontal) {
  const auto [left, right] = EyePair(Viewer({0, -800, 100}), 64);
  EXPECT_EQ(left, Eigen::Vector3d(-32, -800, 100));
  EXPECT_EQ(right, Eigen::Vector3d(32, -800, 100));
}

TEST(StereoPlacement, PlaneMirrorPlacesTheExactMirrorImageWhateverDeltaAndMu) {
  for (bool analytic : {true, false}) {
    const OpticsScene scene({testing::PlaneMirror(analytic)});
    const mesh::TriMesh target = testing::Knot();
    DeformOptions options;
    options.delta = 0.5;  // delta/mu alone would put the vertices elsewhere on their rays
    options.mu = 2;
    StereoPlacement stereo;
    const DeformResult result = PlaceStereo(scene, Viewer({50, -800, 100}), target, options, &stereo);
    ASSERT_EQ(result.stereo_placed, target.NumVertices()) << (analytic ? "analytic" : "mesh");
    EXPECT_EQ(result.stereo_unrealisable, 0);
    const double D = mesh::BoundingBox(target.V).diagonal().norm();
    double worst = 0;
    for (int v = 0; v < target.NumVertices(); ++v) {
      const Eigen::Vector3d p = target.V.row(v);
      worst = std::max(worst, (result.mesh.V.row(v).transpose() - Eigen::Vector3d(p.x(), -p.y(), p.z())).norm());
    }
    EXPECT_LT(worst, 1e-6 * D) << (analytic ? "analytic" : "mesh");
    EXPECT_LT(stereo.residual_max_mm, 1e-6 * D);  // the two rays cross exactly
  }
}

// The per-vertex record: on a plane mirror both eyes' rays meet exactly
// (no disparity); full stereo placement has no depth error, and the delta/mu
// place (blend 0) is as far off as the record says.
TEST(StereoPlacement, PerVertexRecordHasNoDisparityOnAPlaneMirrorAndNamesTheDepthErrorOfDelta) {
  const OpticsScene scene({testing::PlaneMirror(true)});
  const mesh::TriMesh target = testing::Knot();
  DeformOptions options;
  options.delta = 0.5;
  StereoPlacement stereo;
  const DeformResult full = PlaceStereo(scene, Viewer({50, -800, 100}), target, options, &stereo);
  ASSERT_EQ(stereo.disparity_arcmin.size(), static_cast<size_t>(target.NumVertices()));
  EXPECT_LT(stereo.disparity_max_arcmin, 1e-6);
  EXPECT_TRUE(std::all_of(full.unrealisable_vertex.begin(), full.unrealisable_vertex.end(), [](auto u) { return u == 0; }));
  options.stereo_blend = 0;  // delta/mu positions, recorded against the stereo ones
  const DeformResult delta = PlaceStereo(scene, Viewer({50, -800, 100}), target, options, &stereo);
  for (const auto& [result, expect_zero] : {std::pair{&full, true}, std::pair{&delta, false}}) {
    std::istringstream csv(StereoVerticesCsv(stereo, result->mesh.V));
    std::string line;
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line, "vertex,realisable,residual_mm,disparity_arcmin,depth_error_mm");
    int rows = 0;
    double worst = 0;
    while (std::getline(csv, line)) {
      int v = -1, realisable = -1;
      double residual = -1, disparity = -1, depth = -1;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d,%d,%lf,%lf,%lf", &v, &realisable, &residual, &disparity, &depth), 5) << line;
      EXPECT_EQ(v, rows++);
      const double expected = (result->mesh.V.row(v) - stereo.position.row(v)).norm();
      EXPECT_NEAR(depth, expected, 1e-5 * std::max(1.0, expected));
      worst = std::max(worst, depth);
    }
    EXPECT_EQ(rows, target.NumVertices());
    if (expect_zero) EXPECT_LT(worst, 1e-6);
    else EXPECT_GT(worst, 10.0);  // delta = 0.5 D puts the knot far off its mirror image
  }
}

// The stereo box from a delta/mu placement (what the studio shows beside
// the current box) is the box of full stereo placement, also where some
// vertices are unserved: half the knot is declared so here, the half of
// largest x, so the box differs from both the delta/mu one and the mirror image's.
TEST(StereoPlacement, StereoPlacedBoxFromDeltaIsTheBoxOfFullStereoPlacement) {
  const OpticsScene scene({testing::PlaneMirror(true)});
  const mesh::TriMesh target = testing::Knot();
  const CameraSpec viewer = Viewer({50, -800, 100});
  const VertexPaths paths = TraceVertexPaths(scene, viewer.eye, target, {});
  StereoPlacement stereo = PlaceForBothEyes(scene, viewer, 64, target, paths, {});
  ASSERT_EQ(stereo.realisable_count, target.NumVertices());
  const Eigen::AlignedBox3d mirror_image = mesh::BoundingBox(stereo.position);
  const double middle = mesh::BoundingBox(target.V).center().x();
  for (int v = 0; v < target.NumVertices(); ++v) {
    if (target.V(v, 0) <= middle) continue;
    stereo.realisable[v] = 0;
    stereo.unserved[v] = 1;
    --stereo.realisable_count;
    ++stereo.unrealisable;
  }
  DeformOptions options;
  options.delta = 0.5;
  const DeformResult delta = PlaceDeformedVertices(target, paths, options, &scene, viewer.eye);
  options.placement = VertexPlacement::kStereo;
  options.stereo_blend = 0.3;
  const DeformResult blended = PlaceDeformedVertices(target, paths, options, &scene, viewer.eye, &stereo);
  options.stereo_blend = 1;
  const DeformResult full = PlaceDeformedVertices(target, paths, options, &scene, viewer.eye, &stereo);
  const Eigen::AlignedBox3d expected = mesh::BoundingBox(full.mesh.V);
  for (const DeformResult* from : {&delta, &blended, &full}) {
    const Eigen::AlignedBox3d box = StereoPlacedBox(stereo, from->mesh.V);
    EXPECT_LT((box.min() - expected.min()).norm(), 1e-9);
    EXPECT_LT((box.max() - expected.max()).norm(), 1e-9);
  }
  const Eigen::AlignedBox3d delta_box = mesh::BoundingBox(delta.mesh.V);
  EXPECT_GT((expected.min() - delta_box.min()).norm() + (expected.max() - delta_box.max()).norm(), 1.0);
  EXPECT_GT((expected.min() - mirror_image.min()).norm() + (expected.max() - mirror_image.max()).norm(), 1.0);
}

// A preview places the target for both eyes whatever the placement (the
// studio shows that size beside the current one): traced once per geometry,
// so a delta change reuses the traces, and the box is the one a direct
// PlaceForBothEyes and full stereo placement give.
TEST(StereoPlacement, PreviewGivesTheStereoBoxWithDeltaTooAndTracesBothEyesOncePerGeometry) {
  Installation inst = LoadInstallation(test_support::ExampleInstallation("occluded"));
  ASSERT_EQ(inst.deformation.placement, VertexPlacement::kDelta);
  const ArtifactEnergy energy(inst, 64, 64);
  const ArtifactEnergy::Preview a = energy.EvaluatePreview(inst);
  Installation moved = inst;
  moved.deformation.delta = 1.2;
  const ArtifactEnergy::Preview b = energy.EvaluatePreview(moved);
  ASSERT_TRUE(a.stereo);
  EXPECT_EQ(a.stereo.get(), b.stereo.get()) << "a delta change traced both eyes again";
  EXPECT_NE(a.evaluation.box.sizes(), b.evaluation.box.sizes());

  const OpticsScene scene(BuildOpticalElements(inst));
  const mesh::TriMesh target = BuildTargetSculpture(inst);
  const VertexPaths paths = TraceVertexPaths(scene, inst.viewer.eye, target, inst.trace);
  const StereoPlacement stereo = PlaceForBothEyes(scene, inst.viewer, inst.deformation.ipd_mm, target, paths, inst.trace);
  EXPECT_EQ(a.stereo->realisable, stereo.realisable);
  EXPECT_EQ(a.stereo->unserved, stereo.unserved);
  for (const Installation* candidate : {&inst, &moved}) {
    DeformOptions full = candidate->deformation;
    full.placement = VertexPlacement::kStereo;
    full.stereo_blend = 1;
    const Eigen::AlignedBox3d expected =
        mesh::BoundingBox(PlaceDeformedVertices(target, paths, full, &scene, inst.viewer.eye, &stereo).mesh.V);
    const Eigen::AlignedBox3d& box = candidate == &inst ? a.stereo_box : b.stereo_box;
    EXPECT_LT((box.min() - expected.min()).norm(), 1e-6);
    EXPECT_LT((box.max() - expected.max()).norm(), 1e-6);
  }
  // With stereo placement the stereo box is the box; the traces are the same ones.
  Installation stereo_inst = inst;
  stereo_inst.deformation.placement = VertexPlacement::kStereo;
  const ArtifactEnergy::Preview c = energy.EvaluatePreview(stereo_inst);
  EXPECT_EQ(c.stereo.get(), a.stereo.get());
  EXPECT_EQ(c.stereo_box.min(), c.evaluation.box.min());
  EXPECT_EQ(c.stereo_box.max(), c.evaluation.box.max());
  EXPECT_EQ(c.deformed.stereo_placed, stereo.realisable_count);
}

TEST(StereoPlacement, ConcaveDomePlacesTheRealImageOfTheMirrorEquation) {
  // A concave dome (R 1000 mm, vertex at the origin, facing -y); the target
  // small and near the axis, 200 mm behind the vertex: the object whose
  // virtual image lies there stands 1 / (2 / R + 1 / 200) = 142.86 mm in
  // front, scaled laterally by that over 200 (paraxial: rays 5 mm off the
  // axis of a 1000 mm sphere, which moves the image by ~h^2 / R = 0.025 mm).
  ShapeSpec cap;
  cap.type = ShapeType::kSphericalCap;
  cap.radius = 1000;
  cap.aperture = 1000;
  const OpticsScene scene({testing::ShapeElement("dome", cap, Material::kMirror, 1,
                                                 Eigen::Affine3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())))});
  const mesh::TriMesh target =
      mesh::Transformed(mesh::MakeIcosphere(2, 3), Eigen::Affine3d(Eigen::Translation3d(Eigen::Vector3d(1, 200, 2))));
  StereoPlacement stereo;
  const DeformResult result = PlaceStereo(scene, Viewer({0, -2500, 0}), target, {}, &stereo);
  ASSERT_EQ(result.stereo_placed, target.NumVertices());
  double worst = 0;
  for (int v = 0; v < target.NumVertices(); ++v) {
    const Eigen::Vector3d p = target.V.row(v);
    const double behind = p.y();  // from the vertex plane, as the paraxial equation measures
    const double before = 1 / (2 / 1000.0 + 1 / behind);
    const Eigen::Vector3d image(p.x() * before / behind, -before, p.z() * before / behind);
    worst = std::max(worst, (result.mesh.V.row(v).transpose() - image).norm());
  }
  EXPECT_LT(worst, 0.02);  // mm: measured 0.0096, of a 143 mm placement
  EXPECT_LT(stereo.residual_max_mm, 0.01);
}

// Not only the bundled example: convex balls drawn at random (radius, eye
// distance and height, where on the ball the target is seen, its depth
// behind the surface within the focal distance, its turn), each sculpted
// with stereo placement and verified from each eye of a pair (+-32 mm), at
// the issue's pixel: 10 deg over 256 px is 15 deg over 384.
TEST(StereoPlacement, RandomConvexBallsWithTheTargetInTheVolumeAreRightForEachEye) {
  std::uint32_t state = 2718;
  auto uniform = [&](double lo, double hi) {  // a portable LCG: the same cases on every machine
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * (state >> 8) / double(1u << 24);
  };
  double stereo_off_centre = 0, mono_off_centre = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const double radius = uniform(80, 400), distance = uniform(3, 10) * radius;
    const double eye_up = uniform(0, 20) * M_PI / 180;
    const Eigen::Vector3d eye = distance * Eigen::Vector3d(0, -std::cos(eye_up), std::sin(eye_up));
    // The target is seen above or below the ball's centre: the eyes' baseline
    // then lies across the plane of incidence, where the ball focuses least.
    const Eigen::Vector3d to_eye = eye.normalized(), right = to_eye.cross(Eigen::Vector3d::UnitZ()).normalized();
    const double tilt = (trial % 2 ? 1 : -1) * uniform(30, 50) * M_PI / 180;
    const Eigen::Vector3d normal = Eigen::AngleAxisd(tilt, right) * Eigen::AngleAxisd(uniform(-10, 10) * M_PI / 180,
                                                                                       Eigen::Vector3d::UnitZ()) * to_eye;
    const Eigen::Vector3d surface = radius * normal, sight = (surface - eye).normalized();
    const Eigen::Vector3d centre = surface + uniform(0.12, 0.2) * radius * sight;
    const double knot = 0.06 * radius;
    char text[1024];
    std::snprintf(text, sizeof text,
                  R"({ "viewer": { "eye": [%.17g, %.17g, %.17g], "look_at": [%.17g, %.17g, %.17g], "fov_deg": %.17g },
  "sculpture": { "shape": { "type": "torus_knot", "radius": %.17g, "tube_radius": %.17g, "segments": 300, "sides": 16 },
                 "transform": { "translate": [%.17g, %.17g, %.17g], "rotate_deg": [90, 0, %.17g] } },
  "optics": [{ "name": "ball", "material": "mirror", "shape": { "type": "sphere", "radius": %.17g } }],
  "deformation": { "placement": "stereo", "ipd_mm": 64 },
  "viewing_zone": { "half_extent_mm": [32, 0, 0], "points": [3, 1, 1], "width": 256, "height": 256 },
  "render": { "width": 256, "height": 256 } })",
                  eye.x(), eye.y(), eye.z(), centre.x(), centre.y(), centre.z(), 10.0,
                  knot, knot / 3, centre.x(), centre.y(), centre.z(), uniform(0, 360), radius);
    const SculptResult r = ComputeSculpt(ParseInstallation(text, "random_ball.json"), {.quiet = true});
    ASSERT_TRUE(r.zone);
    const ZonePoint &left = r.zone->At(0, 0, 0), &right_eye = r.zone->At(2, 0, 0);
    std::printf("ball R %.0f mm, eye at %.0f mm: %d of %d vertices placed for both eyes, %d unrealisable, %d not seen "
                "in the ball; median error %.3f / %.3f / %.3f px\n",
                radius, distance, r.deformed.stereo_placed, r.target.NumVertices(), r.deformed.stereo_unrealisable,
                r.target.NumVertices() - r.deformed.mapped, left.error_px_median,
                r.stats.error_px_median, right_eye.error_px_median);
    EXPECT_GE(r.deformed.mapped, 0.9 * r.target.NumVertices()) << "trial " << trial;  // a knot may stick out of the ball
    EXPECT_GE(r.deformed.stereo_placed, 0.98 * r.deformed.mapped) << "trial " << trial;
    for (const ZonePoint* p : {&left, &right_eye}) {
      EXPECT_GT(p->both_pixels, 200) << "trial " << trial;
      EXPECT_LE(p->error_px_median, 0.5) << "trial " << trial;
    }
    EXPECT_LE(r.stats.error_px_median, 0.5) << "trial " << trial;
    // The same knot placed by delta/mu for the design eye alone.
    Installation mono = r.installation;
    mono.deformation.placement = VertexPlacement::kDelta;
    const SculptResult m = ComputeSculpt(mono, {.quiet = true});
    stereo_off_centre += left.error_px_median + right_eye.error_px_median;
    mono_off_centre += m.zone->At(0, 0, 0).error_px_median + m.zone->At(2, 0, 0).error_px_median;
  }
  std::printf("off-centre median error summed over the balls: stereo %.3f px, delta/mu %.3f px\n", stereo_off_centre,
              mono_off_centre);
  EXPECT_LT(stereo_off_centre, mono_off_centre / 3);
}

TEST(StereoPlacement, DeepBehindTheBallNoPositionServesBothEyesAndSculptSaysSo) {
  // examples/sphere-mirror's knot sits ~40 mm inside the 150 mm ball, where a
  // convex mirror's reflected rays from the two eyes diverge.
  std::ifstream in(test_support::ExampleInstallation("sphere-mirror"));
  nlohmann::json inst = nlohmann::json::parse(in, nullptr, true, true);
  inst["deformation"]["placement"] = "stereo";
  const fs::path dir = test_support::EmptyOutputDir("stereo", "sphere_mirror");
  std::ofstream(dir / "installation.json") << inst.dump(2);
  RunSculpt(dir / "installation.json", dir / "out", {.width = 128, .height = 128, .quiet = true});
  std::ifstream summary_file(dir / "out" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(summary_file);
  const int placed = s["stereo"]["placed"], unrealisable = s["stereo"]["unrealisable"];
  EXPECT_GT(unrealisable, 0);
  EXPECT_EQ(placed + unrealisable, s["vertices"]["mapped"].get<int>());
  // Seen by the pair of eyes wrong: a class of its own, counted in E.
  const nlohmann::json& a = s["artifacts"];
  EXPECT_GT(a["D"].get<int>(), 0);
  EXPECT_NEAR(a["E"].get<double>(),
              0.1 * a["R"].get<int>() + a["O"].get<int>() + a["P"].get<int>() + a["D"].get<int>(), 1e-9);
  EXPECT_TRUE(fs::exists(dir / "out" / "mask_D.png"));
  // Every vertex the design eye sees through the ball has a row; the unserved ones say so.
  std::ifstream csv(dir / "out" / s["stereo"]["file"].get<std::string>());
  std::string line;
  int rows = 0, unserved = 0;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    ++rows;
    unserved += line.find(",0,,,") != std::string::npos;
  }
  EXPECT_EQ(rows, s["vertices"]["mapped"].get<int>());
  EXPECT_EQ(unserved, unrealisable);
  EXPECT_GE(s["stereo"]["disparity_max_arcmin"].get<double>(), s["stereo"]["disparity_median_arcmin"].get<double>());
  // The side view shows the target outside the realisable volume, in its own colour.
  const cv::Mat side = ReadColourImage(dir / "out" / "side_view.png");
  int unserved_pixels = 0;
  for (int y = 0; y < side.rows; ++y)
    for (int x = 0; x < side.cols; ++x) {
      const cv::Vec3b p = side.at<cv::Vec3b>(y, x);
      unserved_pixels += p[0] == kSideViewUnservedBgr[0] && p[1] == kSideViewUnservedBgr[1] && p[2] == kSideViewUnservedBgr[2];
    }
  EXPECT_GT(unserved_pixels, 100);
  const auto left = s["stereo"]["left_eye"].get<std::vector<double>>(), right = s["stereo"]["right_eye"].get<std::vector<double>>();
  const Eigen::Vector3d l(left[0], left[1], left[2]), r(right[0], right[1], right[2]);
  EXPECT_NEAR((r - l).norm(), 64, 1e-9);
  EXPECT_LT((0.5 * (l + r) - Eigen::Vector3d(0, -1200, 250)).norm(), 1e-9);
}

}  // namespace
}  // namespace anamorph::optics
