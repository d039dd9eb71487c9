// End to end on the synthetic scanner: three partial scans of a 1000 mm dome
// (and a saddle) with ripple, noise, outliers, holes, bench and clamp ring.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <iostream>

#include "anamorph/scan/pipeline.h"
#include "pcl_baseline.h"
#include "truth.h"

namespace anamorph::scan {
namespace {

SimulateOptions Scene(const std::string& shape) {
  SimulateOptions o;
  o.shape = shape;
  o.radius_mm = shape == "dome" ? 1000 : 1500;
  o.points_per_scan = 250000;
  return o;
}

void CheckRecovery(const std::string& shape) {
  const SimulatedScans sim = SimulateScans(Scene(shape));
  ScanOptions opt;
  const ScanResult r = ProcessScans(sim.scans, opt);
  for (int k = 0; k < 3; ++k) {
    const double mis = testing::MisalignmentRms(sim, k, r.registration.first_from_scan[k], true);
    const double shift = testing::MisalignmentRms(sim, k, r.registration.first_from_scan[k], false);
    std::cout << shape << " scan " << k << ": surface misalignment " << mis << " mm, displacement " << shift
              << " mm, rms " << r.registration.rms_mm[k]
              << " constraint " << r.registration.constraint[k] << " contrast " << r.registration.coarse_contrast[k]
              << "\n";
    EXPECT_LE(mis, 0.05) << "scan " << k;
    EXPECT_LE(shift, 0.25) << "scan " << k;
  }
  const double ra = sim.options.aperture_mm / 2;
  const testing::SurfaceError e = testing::CompareToTruth(sim, r.mirror.V, r.mirror.N, ra - 5);
  std::cout << shape << ": " << r.fit.aperture << " aperture, " << r.fit.basis << " order " << r.fit.residual_order << ", fit rms " << r.fit.rms_mm << " mm, height rms "
            << e.height_rms_mm << " mm, normal mean " << e.normal_mean_deg << " deg, max " << e.normal_max_deg
            << " deg, aperture " << r.fit.aperture_diameter_mm << ", R " << r.fit.sphere_radius_mm
            << " slope err " << r.fit.slope_error_mrad << " mrad\n";
  for (auto& [k, v] : r.seconds) std::cout << "  " << k << " " << v << " s\n";
  EXPECT_LE(e.height_rms_mm, 0.05);
  EXPECT_LE(e.normal_mean_deg, 0.05);
  EXPECT_GT(e.samples, 1000);
  EXPECT_TRUE(r.fit.height_field);
  EXPECT_EQ(r.fit.folded_fraction, 0.0);
  EXPECT_EQ(r.fit.frame_tilt_deg, 0.0);
  if (shape == "dome") {
    // The standard PCL pipeline on the same registered points, normals from
    // triangles (sign-free comparison: the triangulation's winding is arbitrary).
    mesh::TriMesh base = testing::PclBaselineMesh(r.mirror_points, 2.0, 8.0);
    const Eigen::Vector3d up = sim.scan_from_fixture[0].linear() * Eigen::Vector3d::UnitZ();
    for (Eigen::Index i = 0; i < base.N.rows(); ++i)
      if (base.N.row(i).dot(up) < 0) base.N.row(i) *= -1;
    const testing::SurfaceError b = testing::CompareToTruth(sim, base.V, base.N, ra - 15);
    std::cout << "PCL MLS + greedy triangulation: normal mean " << b.normal_mean_deg << " deg over " << b.samples
              << " vertices; ours " << e.normal_mean_deg << " deg (" << b.normal_mean_deg / e.normal_mean_deg << " x)\n";
    EXPECT_GT(b.samples, 1000);
    EXPECT_GE(b.normal_mean_deg, 5 * e.normal_mean_deg);
  }
}

TEST(ScanPipeline, ThreadCountIsHonouredAndDoesNotChangeTheResult) {
  SimulateOptions so = Scene("dome");
  so.points_per_scan = 100000;
  so.seed = 3;
  const SimulatedScans sim = SimulateScans(so);
  std::vector<ScanResult> results;
  for (int threads : {1, 2}) {
    ScanOptions o;
    o.threads = threads;
    int concurrency = 0;  // of the task arena the steps run in, seen from the progress callback
    o.progress = [&](const std::string&) { concurrency = std::max(concurrency, tbb::this_task_arena::max_concurrency()); };
    results.push_back(ProcessScans(sim.scans, o));
    std::cout << threads << " thread(s):";
    for (const auto& [step, seconds] : results.back().seconds) std::cout << " " << step << " " << seconds << " s";
    std::cout << "\n";
    EXPECT_EQ(results.back().threads, threads);
    EXPECT_EQ(concurrency, threads);
  }
  const ScanResult &a = results[0], &b = results[1];
  for (int k = 0; k < 3; ++k)
    EXPECT_LT((a.registration.first_from_scan[k].matrix() - b.registration.first_from_scan[k].matrix()).cwiseAbs().maxCoeff(),
              1e-9);
  EXPECT_NEAR(a.fit.rms_mm, b.fit.rms_mm, 1e-12);
  ASSERT_EQ(a.mirror.V.rows(), b.mirror.V.rows());
  EXPECT_LT((a.mirror.V - b.mirror.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.mirror.N - b.mirror.N).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ScanPipeline, RecoversDome) { CheckRecovery("dome"); }
TEST(ScanPipeline, RecoversSaddle) { CheckRecovery("saddle"); }

TEST(ScanPipeline, RecoversRectangularSaddle) {
  // A 240 x 160 mm saddle (R = 1500 mm) turned by 20 deg inside the ring
  // opening, the bench showing through around it; same ripple, noise,
  // outliers, holes and motions as the round mirrors.
  SimulateOptions so = Scene("saddle");
  so.mirror_shape = "rectangle";
  so.mirror_angle_deg = 20;
  const SimulatedScans sim = SimulateScans(so);
  const ScanResult r = ProcessScans(sim.scans, ScanOptions{});
  for (int k = 1; k < 3; ++k) {
    const double mis = testing::MisalignmentRms(sim, k, r.registration.first_from_scan[k], true);
    std::cout << "rectangle scan " << k << ": surface misalignment " << mis << " mm\n";
    EXPECT_LE(mis, 0.05) << "scan " << k;
  }
  const testing::SurfaceError e = testing::CompareToTruthInset(sim, r.mirror.V, r.mirror.N, 5);
  const double w = std::max(r.fit.aperture_size_mm.x(), r.fit.aperture_size_mm.y());
  const double d = std::min(r.fit.aperture_size_mm.x(), r.fit.aperture_size_mm.y());
  std::cout << "rectangle: " << r.fit.aperture << " aperture " << w << " x " << d << " mm (coverage disk "
            << r.fit.disk_coverage << ", rectangle " << r.fit.rect_coverage << "), " << r.fit.basis << " order "
            << r.fit.residual_order << ", fit rms " << r.fit.rms_mm << " mm, height rms " << e.height_rms_mm
            << " mm, normal mean " << e.normal_mean_deg << " deg, max " << e.normal_max_deg << " deg over "
            << e.samples << " vertices, slope err " << r.fit.slope_error_mrad << " mrad\n";
  EXPECT_EQ(r.fit.aperture, "rectangle");
  EXPECT_EQ(r.fit.basis, "legendre");
  EXPECT_NEAR(w, 240, 2);
  EXPECT_NEAR(d, 160, 2);
  EXPECT_GE(r.fit.residual_order, 4);
  EXPECT_GT(e.samples, 1000);
  EXPECT_LE(e.height_rms_mm, 0.05);
  EXPECT_LE(e.normal_mean_deg, 0.05);
  // The mesh covers the rectangle, not the ring opening.
  const Eigen::Isometry3d fixture_from_first = sim.scan_from_fixture[0].inverse();
  int off = 0;
  for (Eigen::Index i = 0; i < r.mirror.V.rows(); ++i) {
    const Eigen::Vector3d q = fixture_from_first * Eigen::Vector3d(r.mirror.V.row(i).transpose());
    // 2 mm: the aperture comes from the 0.1 % / 99.9 % quantiles of noisy points.
    bool near = false;
    for (double dx : {-2.0, 0.0, 2.0})
      for (double dy : {-2.0, 0.0, 2.0}) near = near || sim.OnMirror(q.x() + dx, q.y() + dy);
    if (!near) ++off;
  }
  EXPECT_EQ(off, 0);
}

}  // namespace
}  // namespace anamorph::scan
