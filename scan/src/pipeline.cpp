#include "anamorph/scan/pipeline.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "threads.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

class Timer {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

long long Total(const std::vector<PointCloud>& scans) {
  long long n = 0;
  for (const auto& s : scans) n += s.size();
  return n;
}

// Rigid alignment of reference points (mirror frame) onto the model height
// field by Gauss-Newton on vertical residuals, 6 DOF.
void AlignToModel(const SurfaceModel& model, Points* P) {
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixX2d xy = P->leftCols(2);
    Eigen::VectorXd h;
    Eigen::MatrixX2d g;
    model.Evaluate(xy, &h, &g);
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    for (Eigen::Index i = 0; i < P->rows(); ++i) {
      if (!model.InAperture((*P)(i, 0), (*P)(i, 1))) continue;
      const Eigen::Vector3d p = P->row(i).transpose();
      const Eigen::Vector3d n(-g(i, 0), -g(i, 1), 1.0);  // unnormalised
      const double r = p.z() - h[i];                     // = n . (p - surface point) for small motion
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = p.cross(n);
      J.tail<3>() = n;
      H += J * J.transpose();
      b += J * r;
    }
    H.diagonal().array() += 1e-9 * H.diagonal().maxCoeff() + 1e-12;
    const Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-b);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    const double a = xi.head<3>().norm();
    if (a > 0) R = Eigen::AngleAxisd(a, xi.head<3>() / a).toRotationMatrix();
    *P = ((*P) * R.transpose()).rowwise() + xi.tail<3>().transpose();
    if (xi.norm() < 1e-10) break;
  }
}

// The fixture of a scan from its segmentation: the clamp plane as the
// reference plane (z = 0, +Z towards the mirror), the rim centre as origin,
// the rim as the ring opening, the clamp plane's height as the plain ring top.
bool FixtureFromSegmentation(const Segmentation& seg, Fixture* f) {
  if (!seg.has_rim || seg.clamp_plane < 0) return false;
  const Eigen::Vector3d ez = seg.axis;
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - ez.x() * ez;
  if (ex.norm() < 0.1) ex = Eigen::Vector3d::UnitY() - ez.y() * ez;
  ex.normalize();
  const Eigen::Vector3d ey = ez.cross(ex);
  Fixture fx;
  fx.has_bench = true;
  fx.has_ring = true;
  // The origin on the clamp plane itself: a rim found on the flange lies
  // below it, and scans whose rims were found on different levels would
  // otherwise disagree in height by the ring's step.
  const ScenePlane& clamp = seg.planes[seg.clamp_plane];
  const Eigen::Vector3d origin = seg.rim_center - (clamp.normal.dot(seg.rim_center) + clamp.offset) * clamp.normal;
  fx.bench.normal = ez;
  fx.bench.offset = -ez.dot(origin);
  Eigen::Matrix3d R;
  R.row(0) = ex.transpose(), R.row(1) = ey.transpose(), R.row(2) = ez.transpose();
  fx.fixture_from_scan.linear() = R;
  fx.fixture_from_scan.translation() = -R * origin;
  fx.ring_height_mm = 0;
  fx.ring_inner_radius_mm = seg.rim_radius_mm;
  fx.ring_outer_radius_mm = seg.rim_radius_mm + seg.planes[seg.clamp_plane].extent_mm;
  *f = fx;
  return true;
}

// The model must be the mirror seen from its reflective side: one smooth,
// non-planar surface facing away from the clamp plane (and the bench), convex
// as a pressed dome is, and filling the rim where one was found. A model
// that fails any of these is refused with the evidence: a wrong mirror is
// worse than none.
void CheckMirror(const Segmentation& seg, const FitSummary& fit, const SurfaceModel& model, const ScanOptions& o) {
  std::vector<std::string> why;
  const double noise = std::max(seg.noise_mm, 1e-3);
  if (fit.rms_mm > o.max_fit_noise_ratio * noise)
    why.push_back("the fitted surface leaves " + Fixed(fit.rms_mm, 3) + " mm rms, more than " +
                  Fixed(o.max_fit_noise_ratio, 1) + " times the measured noise " + Fixed(noise, 3) +
                  " mm: the points taken for the mirror are not one smooth surface");
  if (seg.clamp_plane >= 0) {
    const Eigen::Vector3d n = model.world_from_mirror.linear() * model.Normal(model.xc, model.yc);
    const double tilt = std::acos(std::clamp(n.normalized().dot(seg.axis), -1.0, 1.0)) * 180 / M_PI;
    if (tilt > o.max_axis_tilt_deg)
      why.push_back("the mirror's normal at its centre is " + Fixed(tilt, 1) + " deg from the clamp plane's axis (" +
                    Fixed(o.max_axis_tilt_deg, 0) + " deg allowed): the surface taken for the mirror does not face "
                    "away from the clamp plane");
    if (seg.has_rim && fit.model == "sphere") {
      // A pressed dome bulges away from the bench: its sphere centre lies on
      // the bench side of the rim plane.
      const double side = (fit.sphere_center_mm - seg.rim_center).dot(seg.axis);
      if (side > 0 && fit.sphere_radius_mm < o.convexity_radius_ratio * seg.rim_radius_mm)
        why.push_back("the best-fit sphere (R " + Fixed(fit.sphere_radius_mm, 1) + " mm) has its centre " +
                      Fixed(side, 1) + " mm on the far side of the rim plane from the bench: the surface is concave "
                      "seen from the scanner (a dome upside down, or the underside taken for the mirror)");
    }
  }
  const double slope_error_deg = fit.slope_error_mrad * 1e-3 * 180 / M_PI;
  if (o.max_slope_error_deg > 0 && slope_error_deg > o.max_slope_error_deg)
    why.push_back("the points do not fix the normals: the fit's own slope standard error is " +
                  Fixed(slope_error_deg, 3) + " deg (RMS over the aperture, " + Fixed(fit.slope_error_mrad * 1000, 0) +
                  " urad; " + Fixed(o.max_slope_error_deg, 3) + " deg allowed) from " + std::to_string(fit.points_used) +
                  " points at " + Fixed(fit.rms_mm, 3) + " mm rms; noise alone tilts them by " +
                  Fixed(fit.normal_error_predicted_deg, 3) + " deg on average over the central 95 % (registration "
                  "errors add to that): scan denser or with less noise");
  if (seg.has_rim && fit.aperture == "round" && fit.disk_coverage < o.min_rim_coverage)
    why.push_back("the mirror points cover only " + Fixed(100 * fit.disk_coverage, 0) + " % of the rim's disk (" +
                  Fixed(100 * o.min_rim_coverage, 0) + " % needed): the surface found is not the one the rim bounds");
  if (why.empty()) return;
  std::string msg = "scan: the mirror found is not trustworthy, nothing written: ";
  for (std::size_t k = 0; k < why.size(); ++k) msg += (k ? "; " : "") + why[k];
  msg += ". Evidence: " + std::to_string(seg.mirror_points) + " mirror points, rim " +
         (seg.has_rim ? Fixed(seg.rim_radius_mm, 1) + " mm (" + seg.rim_method + ")" : std::string("none")) + ", " +
         std::to_string(seg.planes.size()) + " planes; crop closer to the mirror or check the scans' orientation";
  throw Error(msg);
}

}  // namespace

void ScanOptions::Check() const {
  import.Check();
  crop.Check();
  outliers.Check();
  fixture.Check();
  registration.Check();
  fit.Check();
  mesh.Check();
  if (!(voxel_mm >= 0)) throw Error("voxel_mm = " + std::to_string(voxel_mm) + ": must be >= 0");
  if (!(die_diameter_mm >= 0)) throw Error("die_diameter_mm = " + std::to_string(die_diameter_mm) + ": must be >= 0");
  if (!(aperture_diameter_mm >= 0))
    throw Error("aperture_diameter_mm = " + std::to_string(aperture_diameter_mm) + ": must be >= 0");
  if (!(edge_margin_mm >= 0)) throw Error("edge_margin_mm = " + std::to_string(edge_margin_mm) + ": must be >= 0");
  if (threads < 0) throw Error("threads = " + std::to_string(threads) + ": must be >= 0 (0: all cores)");
  if (!(max_fit_noise_ratio >= 1))
    throw Error("max_fit_noise_ratio = " + std::to_string(max_fit_noise_ratio) + ": must be >= 1");
  if (!(max_axis_tilt_deg > 0 && max_axis_tilt_deg <= 90))
    throw Error("max_axis_tilt_deg = " + std::to_string(max_axis_tilt_deg) + ": must be in (0, 90]");
  if (!(convexity_radius_ratio >= 0))
    throw Error("convexity_radius_ratio = " + std::to_string(convexity_radius_ratio) + ": must be >= 0");
  if (!(max_slope_error_deg >= 0))
    throw Error("max_slope_error_deg = " + std::to_string(max_slope_error_deg) + ": must be >= 0 (0: no limit)");
  if (!(min_rim_coverage >= 0 && min_rim_coverage <= 1))
    throw Error("min_rim_coverage = " + std::to_string(min_rim_coverage) + ": must be in [0, 1]");
}

namespace {

void Say(const ScanOptions& o, const std::string& s) {
  if (o.progress) o.progress(s);
}

// Per-scan steps run in parallel over the scans (each scan's result does not
// depend on the others, so neither does the outcome on the thread count).
void ForEachScan(int n, const std::function<void(int)>& step) {
  tbb::parallel_for(0, n, [&](int i) { step(i); });
}

// Validate, crop, remove outliers, and the optional voxel grid.
void CleanScans(std::vector<PointCloud>& scans, const ScanOptions& o, ScanResult& res) {
  const int n = static_cast<int>(scans.size());
  for (int i = 0; i < n; ++i) ValidateCloud(scans[i], scans[i].name.empty() ? "scan " + std::to_string(i) : scans[i].name);
  res.points_in = Total(scans);
  res.counts.push_back({"import", res.points_in});
  ForEachScan(n, [&](int i) { scans[i] = Select(scans[i], CropIndices(scans[i], o.crop)); });
  res.counts.push_back({"crop", Total(scans)});
  for (int i = 0; i < n; ++i)
    if (scans[i].size() < 100)
      throw Error("scan '" + scans[i].name + "': only " + std::to_string(scans[i].size()) +
                  " points left after the crop; widen the crop box or radius");
  std::vector<long long> after_outliers(n);
  ForEachScan(n, [&](int i) {
    if (o.remove_outliers) scans[i] = Select(scans[i], StatisticalInliers(scans[i], o.outliers));
    after_outliers[i] = scans[i].size();
    if (o.voxel_mm > 0) scans[i] = VoxelDownsample(scans[i], o.voxel_mm);
  });
  res.counts.push_back({"outliers", std::accumulate(after_outliers.begin(), after_outliers.end(), 0LL)});
  res.counts.push_back({"voxel", Total(scans)});
}

// Of several scans, each one's own segmentation gives its clamp plane and
// rim (five degrees of freedom; the bolts and blocks above the plane fix the
// sixth in the registration); a scan where that finds no rim falls back to
// the bench and ring of FindFixture. `spacing` gets each scan's point spacing
// (0 where it was not segmented).
std::vector<Fixture> FindFixtures(const std::vector<PointCloud>& scans, const ScanOptions& o, int threads,
                                  std::vector<double>& spacing, ScanResult& res) {
  const int n = static_cast<int>(scans.size());
  std::vector<Fixture> fixtures(n);
  spacing.assign(n, 0.0);
  ForEachScan(n, [&](int i) {
    if (n > 1) {
      SegmentOptions so = o.segment;
      so.threads = threads;
      try {
        const Segmentation seg = SegmentScene(scans[i].P, so);
        spacing[i] = seg.point_spacing_mm;
        if (FixtureFromSegmentation(seg, &fixtures[i])) return;
      } catch (const Error&) {
        // no curved surface in this scan: use the bench
      }
    }
    fixtures[i] = FindFixture(scans[i], o.fixture);
  });
  for (int i = 0; i < n; ++i)
    if (!fixtures[i].note.empty()) res.warnings.push_back(scans[i].name + ": " + fixtures[i].note);
  return fixtures;
}

void Register(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures, const std::vector<double>& spacing,
              const ScanOptions& o, int threads, ScanResult& res) {
  RegistrationOptions ro = o.registration;
  ro.threads = threads;
  // Height-image cells of the rotation search hold a few points each at the
  // measured density (5 spacings: about 6 points a cell).
  const double widest = *std::max_element(spacing.begin(), spacing.end());
  if (widest > 0) ro.point_spacing_mm = widest;
  if (5 * widest > ro.height_cell_mm) {
    ro.height_cell_mm = 5 * widest;
    Say(o, "rotation search on " + std::to_string(ro.height_cell_mm) + " mm cells (5 point spacings)");
  }
  res.registration = RegisterScans(scans, fixtures, ro);
  for (const auto& w : res.registration.warnings) res.warnings.push_back(w);
  std::string rms;
  for (double r : res.registration.rms_mm) rms += " " + std::to_string(r);
  Say(o, "registered: rms per scan (mm):" + rms);
}

// Every scan's points in the first scan's frame.
Points MergeInFirstFrame(const std::vector<PointCloud>& scans, const RegistrationSummary& registration) {
  Points scene(Total(scans), 3);
  Eigen::Index at = 0;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const Eigen::Isometry3d T = registration.first_from_scan[i];
    scene.middleRows(at, scans[i].size()) = (scans[i].P * T.linear().transpose()).rowwise() + T.translation().transpose();
    at += scans[i].size();
  }
  return scene;
}

// The mirror points to fit, within the rim (less the edge margin) or the die
// circle; sets res.fit_radius_mm and the fit's axis and aperture hints.
Points SelectMirrorPoints(const Points& scene, const Segmentation& seg, const Fixture& f0, const ScanOptions& o,
                          FitOptions& fo, ScanResult& res) {
  double crop_radius = 0;
  fo.up = seg.axis;
  if (seg.has_rim) fo.aperture_center = seg.rim_center;
  std::vector<int> keep;
  if (o.die_diameter_mm > 0 && !seg.has_rim) {
    // No rim in the scene (a sparse photo cloud, no clamp region): the die
    // circle is placed about the first scan's fixture (bench plane and ring
    // centre) and holds every point above half the ring height.
    if (!f0.has_bench)
      throw Error("--die-diameter needs the rim of the mirror or the bench and clamp ring in the first scan to place "
                  "the die circle (" + (f0.note.empty() ? std::string("neither found") : f0.note) +
                  "); crop with --crop-radius instead");
    crop_radius = o.die_diameter_mm / 2;
    fo.up = f0.bench.normal;
    const Eigen::Isometry3d scan_from_fixture = f0.fixture_from_scan.inverse();
    if (f0.has_ring) fo.aperture_center = scan_from_fixture * Eigen::Vector3d(0, 0, f0.ring_height_mm);
    for (Eigen::Index k = 0; k < scene.rows(); ++k) {
      const Eigen::Vector3d q = f0.fixture_from_scan * Eigen::Vector3d(scene.row(k).transpose());
      if (std::hypot(q.x(), q.y()) < crop_radius && q.z() > 0.5 * f0.ring_height_mm) keep.push_back(static_cast<int>(k));
    }
    res.warnings.push_back("no rim found: the die circle is placed about the first scan's clamp ring");
    res.die_circle_about_fixture = true;
    res.fixture = f0;
  } else {
    if (o.die_diameter_mm > 0) crop_radius = o.die_diameter_mm / 2;
    else if (seg.has_rim) crop_radius = seg.rim_radius_mm - o.edge_margin_mm;
    for (Eigen::Index k = 0; k < scene.rows(); ++k) {
      if (seg.labels[k] != PointClass::kMirror) continue;
      if (crop_radius > 0) {
        const Eigen::Vector3d d = scene.row(k).transpose() - seg.rim_center;
        if ((d - d.dot(seg.axis) * seg.axis).norm() >= crop_radius) continue;
      }
      keep.push_back(static_cast<int>(k));
    }
  }
  Points mirror(keep.size(), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) mirror.row(k) = scene.row(keep[k]);
  res.fit_radius_mm = crop_radius;
  if (o.aperture_diameter_mm > 0) fo.aperture_radius_mm = o.aperture_diameter_mm / 2;
  else if (crop_radius > 0) fo.aperture_radius_mm = crop_radius;
  return mirror;
}

// At most 200 000 of the scene's points with their classes, for the picture.
void KeepScenePreview(const Points& scene, const Segmentation& seg, ScanResult& res) {
  const Eigen::Index step = std::max<Eigen::Index>(1, scene.rows() / 200000);
  const Eigen::Index m = (scene.rows() + step - 1) / step;
  res.scene_preview.resize(m, 3);
  res.scene_preview_class.resize(m);
  for (Eigen::Index k = 0; k < m; ++k)
    res.scene_preview.row(k) = scene.row(k * step), res.scene_preview_class[k] = seg.labels[k * step];
}

// The deviation of a reference mesh from the fitted model: centre and axis
// matched, then a rigid best fit.
void CompareWithReference(const std::string& reference, ScanResult& res) {
  const mesh::TriMesh ref = mesh::LoadMesh(reference);
  const Eigen::RowVector3d mean = ref.V.colwise().mean();
  const Points C = ref.V.rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C.transpose() * C);
  Eigen::Vector3d ez = eig.eigenvectors().col(0);
  if (ez.z() < 0) ez = -ez;
  Eigen::Vector3d ex = (Eigen::Vector3d::UnitX() - ez.x() * ez).normalized();
  Eigen::Matrix3d R;
  R.row(0) = ex.transpose(), R.row(1) = ez.cross(ex).transpose(), R.row(2) = ez.transpose();
  Points P = C * R.transpose();
  const double z_here = res.model.Height(res.model.xc, res.model.yc);
  double z_ref = 0;
  {
    // Height of the reference near its centre.
    double best = 1e300;
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (P.row(i).head<2>().norm() < best) best = P.row(i).head<2>().norm(), z_ref = P(i, 2);
  }
  P.col(0).array() += res.model.xc;
  P.col(1).array() += res.model.yc;
  P.col(2).array() += z_here - z_ref;
  AlignToModel(res.model, &P);
  Eigen::MatrixX2d xy = P.leftCols(2);
  Eigen::VectorXd h;
  res.model.Evaluate(xy, &h, nullptr);
  res.reference_deviation = P.col(2) - h;
  double sse = 0, lo = 1e300, hi = -1e300;
  int n = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (!res.model.InAperture(P(i, 0), P(i, 1))) {
      res.reference_deviation[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const double d = res.reference_deviation[i];
    sse += d * d, lo = std::min(lo, d), hi = std::max(hi, d), ++n;
  }
  if (n == 0) throw Error("reference '" + reference + "' does not cover the mirror's aperture after alignment");
  res.has_reference = true;
  res.reference_rms_mm = std::sqrt(sse / n);
  res.reference_pv_mm = hi - lo;
  res.reference_points = std::move(P);
}

ScanResult Process(std::vector<PointCloud> scans, const ScanOptions& o, int threads) {
  ScanResult res;
  res.threads = threads;
  Timer timer;
  CleanScans(scans, o, res);
  res.seconds.push_back({"import_crop_clean", timer.Lap()});
  Say(o, "cleaned " + std::to_string(scans.size()) + " scans: " + std::to_string(Total(scans)) + " points");

  std::vector<double> spacing;
  const std::vector<Fixture> fixtures = FindFixtures(scans, o, threads, spacing, res);
  res.seconds.push_back({"fixture", timer.Lap()});
  Register(scans, fixtures, spacing, o, threads, res);
  res.seconds.push_back({"registration", timer.Lap()});

  // Segmentation of the whole scene in the first scan's frame: planes,
  // mirror, clutter and the rim, with thresholds from the measured noise.
  const Points scene = MergeInFirstFrame(scans, res.registration);
  SegmentOptions sego = o.segment;
  sego.threads = threads;
  res.segmentation = SegmentScene(scene, sego);
  for (const auto& d : res.segmentation.decisions) Say(o, "segment: " + d);
  res.counts.push_back({"planes", res.segmentation.plane_points});
  res.counts.push_back({"clutter", res.segmentation.clutter_points});
  FitOptions fo = o.fit;
  fo.threads = threads;
  Points mirror = SelectMirrorPoints(scene, res.segmentation, fixtures[0], o, fo, res);
  KeepScenePreview(scene, res.segmentation, res);
  res.segmentation.labels.clear();
  res.segmentation.plane_of.clear();
  res.counts.push_back({"mirror", static_cast<long long>(mirror.rows())});
  res.seconds.push_back({"segmentation", timer.Lap()});

  Say(o, "fitting " + std::to_string(mirror.rows()) + " mirror points");
  res.model = FitSurface(mirror, fo, &res.fit);
  CheckMirror(res.segmentation, res.fit, res.model, o);
  res.warnings.insert(res.warnings.end(), res.fit.warnings.begin(), res.fit.warnings.end());
  res.points_used = res.fit.points_used;
  res.mirror_points = std::move(mirror);
  res.seconds.push_back({"fit", timer.Lap()});
  res.mirror = MakeMirrorMesh(res.model, o.mesh);
  res.seconds.push_back({"mesh", timer.Lap()});
  if (!o.reference.empty()) {
    CompareWithReference(o.reference, res);
    res.seconds.push_back({"reference", timer.Lap()});
  }
  return res;
}

}  // namespace

ScanResult ProcessScans(std::vector<PointCloud> scans, const ScanOptions& o) {
  o.Check();
  if (scans.empty()) throw Error("scan: no input scans given");
  const int threads = ResolveThreads(o.threads);
  tbb::task_arena arena(threads);
  return arena.execute([&] { return Process(std::move(scans), o, threads); });
}

}  // namespace anamorph::scan
