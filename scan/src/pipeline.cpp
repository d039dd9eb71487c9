#include "anamorph/scan/pipeline.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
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
}

namespace {

ScanResult Process(std::vector<PointCloud> scans, const ScanOptions& o, int threads) {
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  ScanResult res;
  res.threads = threads;
  Timer timer;
  const int n = static_cast<int>(scans.size());
  for (int i = 0; i < n; ++i) ValidateCloud(scans[i], scans[i].name.empty() ? "scan " + std::to_string(i) : scans[i].name);
  res.points_in = Total(scans);
  res.counts.push_back({"import", res.points_in});
  // Per-scan steps run in parallel over the scans (each scan's result does not
  // depend on the others, so neither does the outcome on the thread count).
  auto each = [&](const std::function<void(int)>& step) { tbb::parallel_for(0, n, [&](int i) { step(i); }); };
  // Crop.
  each([&](int i) { scans[i] = Select(scans[i], CropIndices(scans[i], o.crop)); });
  res.counts.push_back({"crop", Total(scans)});
  for (int i = 0; i < n; ++i)
    if (scans[i].size() < 100)
      throw Error("scan '" + scans[i].name + "': only " + std::to_string(scans[i].size()) +
                  " points left after the crop; widen the crop box or radius");
  // Clean: outliers, optional voxel grid.
  std::vector<long long> after_outliers(n);
  each([&](int i) {
    if (o.remove_outliers) scans[i] = Select(scans[i], StatisticalInliers(scans[i], o.outliers));
    after_outliers[i] = scans[i].size();
    if (o.voxel_mm > 0) scans[i] = VoxelDownsample(scans[i], o.voxel_mm);
  });
  res.counts.push_back({"outliers", std::accumulate(after_outliers.begin(), after_outliers.end(), 0LL)});
  res.counts.push_back({"voxel", Total(scans)});
  res.seconds.push_back({"import_crop_clean", timer.Lap()});
  say("cleaned " + std::to_string(n) + " scans: " + std::to_string(Total(scans)) + " points");
  // Fixture.
  std::vector<Fixture> fixtures(n);
  each([&](int i) { fixtures[i] = FindFixture(scans[i], o.fixture); });
  for (int i = 0; i < n; ++i)
    if (!fixtures[i].note.empty()) res.warnings.push_back(scans[i].name + ": " + fixtures[i].note);
  res.seconds.push_back({"fixture", timer.Lap()});
  // Register.
  RegistrationOptions ro = o.registration;
  ro.threads = threads;
  res.registration = RegisterScans(scans, fixtures, ro);
  for (const auto& w : res.registration.warnings) res.warnings.push_back(w);
  res.seconds.push_back({"registration", timer.Lap()});
  say("registered: rms per scan (mm):" + [&] {
    std::string s;
    for (double r : res.registration.rms_mm) s += " " + std::to_string(r);
    return s;
  }());
  // Mirror segmentation in the first scan's frame: drop the bench, keep the
  // ring opening (or the die circle) minus a margin.
  const Fixture& f0 = fixtures[0];
  std::vector<Points> parts;
  long long after_bench = 0;
  Eigen::Index total = 0;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const Eigen::Isometry3d T = res.registration.first_from_scan[i];
    const Fixture& fi = fixtures[i];
    std::vector<int> keep;
    for (int k = 0; k < scans[i].size(); ++k) {
      const Eigen::Vector3d p = scans[i].P.row(k).transpose();
      if (o.remove_bench && fi.has_bench && std::abs(fi.bench.Distance(p)) < 3 * o.fixture.plane_threshold_mm) continue;
      keep.push_back(k);
    }
    after_bench += static_cast<long long>(keep.size());
    Points P(keep.size(), 3);
    for (std::size_t k = 0; k < keep.size(); ++k) P.row(k) = (T * Eigen::Vector3d(scans[i].P.row(keep[k]).transpose())).transpose();
    total += P.rows();
    parts.push_back(std::move(P));
  }
  res.counts.push_back({"bench", after_bench});
  Points all(total, 3);
  {
    Eigen::Index at = 0;
    for (const auto& P : parts) all.middleRows(at, P.rows()) = P, at += P.rows();
  }
  double crop_radius = 0;
  if (o.die_diameter_mm > 0) crop_radius = o.die_diameter_mm / 2;
  else if (f0.has_ring) crop_radius = f0.ring_inner_radius_mm - o.edge_margin_mm;
  FitOptions fo = o.fit;
  fo.threads = threads;
  if (f0.has_bench) {
    fo.up = f0.bench.normal;
    const Eigen::Isometry3d scan_from_fixture = f0.fixture_from_scan.inverse();
    if (f0.has_ring) fo.aperture_center = scan_from_fixture * Eigen::Vector3d(0, 0, f0.ring_height_mm);
  }
  if (crop_radius > 0) {
    if (!f0.has_bench)
      throw Error("--die-diameter needs the bench and clamp ring in the first scan to place the die circle; "
                  "crop with --crop-radius instead");
    std::vector<int> keep;
    for (Eigen::Index k = 0; k < all.rows(); ++k) {
      const Eigen::Vector3d q = f0.fixture_from_scan * Eigen::Vector3d(all.row(k).transpose());
      if (std::hypot(q.x(), q.y()) < crop_radius && q.z() > 0.5 * f0.ring_height_mm) keep.push_back(static_cast<int>(k));
    }
    Points m(keep.size(), 3);
    for (std::size_t k = 0; k < keep.size(); ++k) m.row(k) = all.row(keep[k]);
    all = std::move(m);
  }
  res.counts.push_back({"mirror", static_cast<long long>(all.rows())});
  if (o.aperture_diameter_mm > 0) fo.aperture_radius_mm = o.aperture_diameter_mm / 2;
  else if (crop_radius > 0) fo.aperture_radius_mm = crop_radius;
  res.seconds.push_back({"segmentation", timer.Lap()});
  say("fitting " + std::to_string(all.rows()) + " mirror points");
  res.model = FitSurface(all, fo, &res.fit);
  res.warnings.insert(res.warnings.end(), res.fit.warnings.begin(), res.fit.warnings.end());
  res.points_used = res.fit.points_used;
  res.mirror_points = std::move(all);
  res.seconds.push_back({"fit", timer.Lap()});
  res.mirror = MakeMirrorMesh(res.model, o.mesh);
  res.seconds.push_back({"mesh", timer.Lap()});
  if (!o.reference.empty()) {
    const mesh::TriMesh ref = mesh::LoadMesh(o.reference);
    // Reference in the mirror frame: centre and axis matched, then rigid best fit.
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
    if (n == 0) throw Error("reference '" + o.reference + "' does not cover the mirror's aperture after alignment");
    res.has_reference = true;
    res.reference_rms_mm = std::sqrt(sse / n);
    res.reference_pv_mm = hi - lo;
    res.reference_points = std::move(P);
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
