// Segmentation of a scene into planes, mirror and clutter with thresholds
// taken from the scene's own noise and point spacing.
#include "anamorph/scan/segment.h"

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <numeric>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/point_index.h"
#include "circle_fit.h"
#include "plane_ransac.h"

namespace anamorph::scan {
namespace {

using internal::FitCircle;

// The analysed subset, centred (PCL works in float).
struct Sample {
  Points P;                 // centred coordinates
  Eigen::Vector3d origin;   // added back for the caller's frame
  std::unique_ptr<PointIndex> index;          // of P
};

// Connected parts of the points with mask[i] (link radius r), largest first.
std::vector<std::vector<int>> Components(const Sample& s, const std::vector<char>& mask, double r) {
  const int n = static_cast<int>(s.P.rows());
  std::vector<char> seen(n, 0);
  std::vector<std::vector<int>> parts;
  std::vector<int> nb;
  for (int i = 0; i < n; ++i) {
    if (!mask[i] || seen[i]) continue;
    std::vector<int> part{i};
    seen[i] = 1;
    for (std::size_t q = 0; q < part.size(); ++q) {
      s.index->WithinRadius(s.P.row(part[q]).transpose(), r, &nb);
      for (const auto j : nb)
        if (mask[j] && !seen[j]) seen[j] = 1, part.push_back(static_cast<int>(j));
    }
    parts.push_back(std::move(part));
  }
  std::stable_sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return parts;
}

// Least-squares plane (PCA) of points.
void FitPlane(const Points& P, const std::vector<int>& idx, Eigen::Vector3d* n, double* offset) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += P.row(i).transpose();
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = P.row(i).transpose() - c;
    cov += d * d.transpose();
  }
  *n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  *offset = -n->dot(c);
}

// Peak-to-valley (5-95 %) of the quadratic part of a quadric fitted to the
// points in the frame of their plane: about 0 for a plane, about the band
// for a curved cap cut out of a smooth surface.
double Bend(const Points& P, const std::vector<int>& idx, const Eigen::Vector3d& n, double offset, double* extent) {
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += P.row(i).transpose();
  c /= static_cast<double>(idx.size());
  const Eigen::Index m = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd A(m, 6);
  Eigen::VectorXd w(m);
  std::vector<double> radius(m);
  double scale = 1;
  for (Eigen::Index k = 0; k < m; ++k) scale = std::max(scale, (P.row(idx[k]).transpose() - c).norm());
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Vector3d d = P.row(idx[k]).transpose() - c;
    const double u = d.dot(e1) / scale, v = d.dot(e2) / scale;
    A.row(k) << u * u, u * v, v * v, u, v, 1;
    w[k] = n.dot(P.row(idx[k]).transpose()) + offset;
    radius[k] = std::hypot(u, v) * scale;
  }
  *extent = Quantile(radius, 0.95);
  if (m < 12) return 0;
  const Eigen::VectorXd q = A.colPivHouseholderQr().solve(w);
  std::vector<double> part(m);
  for (Eigen::Index k = 0; k < m; ++k) part[k] = A.row(k).head<3>().dot(q.head<3>());
  return Quantile(part, 0.95) - Quantile(part, 0.05);
}

// Sphere through points, robust to a minority off it: algebraic fit, then
// refits on the points within 3 robust sigmas (MAD) of the last one.
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0, sigma = 1e300;  // sigma: 1.4826 MAD of the distances
};

bool RobustSphere(const Points& P, const std::vector<int>& idx, Sphere* out) {
  if (idx.size() < 40) return false;
  // Start from the inner half (nearest the centroid): walls and ring parts
  // linked to the mirror lie at its outside.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += P.row(i).transpose();
  mean /= static_cast<double>(idx.size());
  std::vector<double> dist(idx.size());
  for (std::size_t m = 0; m < idx.size(); ++m) dist[m] = (P.row(idx[m]).transpose() - mean).norm();
  const double inner = Quantile(dist, 0.5);
  std::vector<int> use;
  for (std::size_t m = 0; m < idx.size(); ++m)
    if (dist[m] <= inner) use.push_back(idx[m]);
  for (int pass = 0; pass < 5; ++pass) {
    if (use.size() < 20) return false;
    Eigen::MatrixXd A(use.size(), 4);
    Eigen::VectorXd b(use.size());
    for (std::size_t m = 0; m < use.size(); ++m) {
      const Eigen::Vector3d p = P.row(use[m]).transpose();
      A.row(m) << p.x(), p.y(), p.z(), 1.0;
      b[m] = -p.squaredNorm();
    }
    const Eigen::Vector4d q = A.colPivHouseholderQr().solve(b);
    const Eigen::Vector3d c = -q.head<3>() / 2;
    const double r2 = c.squaredNorm() - q[3];
    if (!(r2 > 0)) return false;
    const double r = std::sqrt(r2);
    // Sigma of the points fitted (the others may be half of the part).
    std::vector<double> ad(use.size());
    for (std::size_t m = 0; m < use.size(); ++m) ad[m] = std::abs((P.row(use[m]).transpose() - c).norm() - r);
    const double sigma = 1.4826 * Quantile(ad, 0.5);
    out->center = c, out->radius = r, out->sigma = sigma;
    use.clear();
    for (int i : idx)
      if (std::abs((P.row(i).transpose() - c).norm() - r) <= 3 * std::max(sigma, 1e-6)) use.push_back(i);
  }
  return true;
}

// What the steps of SegmentScene share: the analysed subset and what each
// step found, in the subset's indices.
struct Analysis {
  explicit Analysis(const SegmentOptions& options) : o(options), rng(options.seed) {}
  void Note(const std::string& decision) { seg.decisions.push_back(decision); }

  const SegmentOptions& o;
  std::mt19937 rng;  // the subset's shuffle, then the plane hypotheses'
  Sample s;
  int n = 0;           // analysed points
  Eigen::Index N = 0;  // all points
  Segmentation seg;
  std::vector<int> plane_of;  // plane id, -1 off the planes
  std::vector<PointClass> label;
  std::vector<char> off_plane;
  double surface_link = 0;              // link radius of the surfaces off the planes
  std::vector<std::vector<int>> parts;  // surfaces off the planes, largest first
  int mirror_part = -1;
  std::vector<int> mirror;  // the mirror's smooth surface
  Sphere dome;
  bool dome_fitted = false;
  double limit = 0;  // of the points kept on the dome's sphere
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();  // the mirror's centroid on the clamp plane
  double r_boundary = 0;  // rim from the outermost points
  double depth = 0;       // their expected depth inside the edge
};

// A deterministic subset of at most o.sample points, centred.
void DrawSample(const Points& all, Analysis& a) {
  const Eigen::Index N = all.rows();
  std::vector<int> pick(static_cast<std::size_t>(N));
  std::iota(pick.begin(), pick.end(), 0);
  if (N > a.o.sample) {
    std::shuffle(pick.begin(), pick.end(), a.rng);
    pick.resize(a.o.sample);
    std::sort(pick.begin(), pick.end());
  }
  Sample& s = a.s;
  const int n = static_cast<int>(pick.size());
  s.origin = all.colwise().mean().transpose();
  s.P.resize(n, 3);
  for (int i = 0; i < n; ++i) s.P.row(i) = all.row(pick[i]) - s.origin.transpose();
  s.index = std::make_unique<PointIndex>(s.P);
  a.n = n;
  a.N = N;
}

// 1. Noise and spacing from k-NN patches of 2000 points; the plane band and
// link radius from them.
void MeasureNoise(Analysis& a) {
  const Sample& s = a.s;
  const int n = a.n;
  Segmentation& seg = a.seg;
  const SegmentOptions& o = a.o;
  const Eigen::Index N = a.N;
  {
    const int probes = std::min(n, 2000), k = 24;
    std::vector<double> sigma(probes), gap(probes);
    tbb::parallel_for(0, probes, [&](int p) {
      const int i = static_cast<int>(static_cast<long long>(p) * n / probes);
      std::vector<int> nb;
      std::vector<double> d2;
      s.index->KNearest(s.P.row(i).transpose(), k, &nb, &d2);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (auto j : nb) c += s.P.row(j).transpose();
      c /= static_cast<double>(nb.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (auto j : nb) {
        const Eigen::Vector3d d = s.P.row(j).transpose() - c;
        cov += d * d.transpose();
      }
      cov /= static_cast<double>(nb.size() - 3);  // three fitted plane parameters
      sigma[p] = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues()[0]));
      gap[p] = nb.size() > 1 ? std::sqrt(d2[1]) : 0.0;
    });
    seg.noise_mm = Quantile(sigma, 0.5);
    seg.spacing_mm = Quantile(gap, 0.5);
    // On a surface the spacing goes as 1 / sqrt(density).
    seg.point_spacing_mm = seg.spacing_mm * std::sqrt(static_cast<double>(n) / static_cast<double>(N));
  }
  // Floor: the float precision of the analysis and a tenth of the spacing.
  const double sigma = std::max({seg.noise_mm, 1e-3, 0.02 * seg.spacing_mm});
  seg.plane_band_mm = o.plane_sigmas * sigma;
  seg.link_mm = o.link_spacings * seg.spacing_mm;
  a.Note("noise " + Fixed(seg.noise_mm, 3) + " mm (median out-of-plane sigma of 24-point patches), point spacing " +
         Fixed(seg.spacing_mm, 2) + " mm over the " + std::to_string(n) + " analysed points: plane band +-" +
         Fixed(seg.plane_band_mm, 3) + " mm (" + Fixed(o.plane_sigmas, 1) + " sigma), link radius " +
         Fixed(seg.link_mm, 2) + " mm (" + Fixed(o.link_spacings, 1) + " spacings)");
}

// 2. Planes: RANSAC on the pool, the largest connected part of the band,
// refitted; a curved candidate is left to the surfaces.
void FindPlanes(Analysis& a) {
  const Sample& s = a.s;
  const int n = a.n;
  Segmentation& seg = a.seg;
  const SegmentOptions& o = a.o;
  std::mt19937& rng = a.rng;
  std::vector<int>& plane_of = a.plane_of;
  plane_of.assign(n, -1);
  std::vector<char> in_pool(n, 1);  // still offered to RANSAC
  for (int round = 0; round < o.max_planes; ++round) {
    std::vector<int> pool;
    for (int i = 0; i < n; ++i)
      if (in_pool[i]) pool.push_back(i);
    if (static_cast<double>(pool.size()) < o.min_plane_share * n || pool.size() < 50) break;
    // Hypothesis on at most 40000 pool points.
    std::vector<int> hyp = pool;
    if (hyp.size() > 40000) {
      std::shuffle(hyp.begin(), hyp.end(), rng);
      hyp.resize(40000);
    }
    Points hc(static_cast<Eigen::Index>(hyp.size()), 3);
    for (std::size_t m = 0; m < hyp.size(); ++m) hc.row(static_cast<Eigen::Index>(m)) = s.P.row(hyp[m]);
    internal::PlaneFit fit;
    if (!internal::FitPlaneRansac(hc, seg.plane_band_mm, 400, false, &fit)) break;
    Eigen::Vector3d nrm(fit.a, fit.b, fit.c);
    double off = fit.d;
    std::vector<char> band(n, 0);
    for (int i : pool) band[i] = std::abs(nrm.dot(s.P.row(i).transpose()) + off) < seg.plane_band_mm;
    auto parts = Components(s, band, seg.link_mm);
    if (parts.empty()) break;
    std::vector<int>& part = parts.front();
    if (static_cast<double>(part.size()) < o.min_plane_share * n) break;
    // Refit on the part and collect its band once more (within the part's reach).
    FitPlane(s.P, part, &nrm, &off);
    double extent = 0;
    const double bend = Bend(s.P, part, nrm, off, &extent);
    for (int i : part) in_pool[i] = 0;
    const std::string what = std::to_string(part.size()) + " points, " + Fixed(extent, 0) + " mm across, bend " +
                             Fixed(bend, 3) + " mm";
    if (bend > 0.5 * seg.plane_band_mm) {
      a.Note("RANSAC candidate " + std::to_string(round) + " (" + what + ") is curved (bend > half the band, " +
             Fixed(0.5 * seg.plane_band_mm, 3) + " mm): not a plane, left to the surfaces");
      continue;
    }
    ScenePlane pl;
    pl.normal = nrm;
    pl.offset = off - nrm.dot(s.origin);  // back in the caller's frame
    pl.points = static_cast<long long>(part.size());
    pl.bend_mm = bend;
    pl.extent_mm = extent;
    pl.role = "plane";
    const int id = static_cast<int>(seg.planes.size());
    for (int i : part) plane_of[i] = id;
    seg.planes.push_back(pl);
    a.Note("plane " + std::to_string(id) + ": " + what + " (flat: bend <= " + Fixed(0.5 * seg.plane_band_mm, 3) + " mm)");
  }
}

// Median nearest-neighbour distance among the points idx (2000 probes).
double OwnSpacing(const Sample& s, const std::vector<int>& idx) {
  Points sub(static_cast<Eigen::Index>(idx.size()), 3);
  for (std::size_t m = 0; m < idx.size(); ++m) sub.row(static_cast<Eigen::Index>(m)) = s.P.row(idx[m]);
  const PointIndex rt(std::move(sub));
  const int probes = std::min<int>(static_cast<int>(idx.size()), 2000);
  std::vector<double> gap(probes, 0.0);
  tbb::parallel_for(0, probes, [&](int p) {
    const int k = static_cast<int>(static_cast<long long>(p) * static_cast<long long>(idx.size()) / probes);
    std::vector<int> nb;
    std::vector<double> d2;
    rt.KNearest(rt.points().row(k).transpose(), 2, &nb, &d2);
    if (nb.size() == 2) gap[p] = std::sqrt(d2[1]);
  });
  return Quantile(gap, 0.5);
}

// 3. Surfaces: connected parts off the planes; the mirror is the largest
// curved one, linked again at its own spacing when it is sparser.
void FindMirror(Analysis& a) {
  const Sample& s = a.s;
  const int n = a.n;
  Segmentation& seg = a.seg;
  const SegmentOptions& o = a.o;
  const std::vector<int>& plane_of = a.plane_of;
  std::vector<char>& off_plane = a.off_plane;
  double& surface_link = a.surface_link;
  off_plane.assign(n, 0);
  for (int i = 0; i < n; ++i) off_plane[i] = plane_of[i] < 0;
  // The surfaces are linked at their own spacing: where the planes are
  // sampled more densely than the rest (a photo cloud's textured bench next
  // to a sparsely matched dome), the spacing of all points would break the
  // mirror into fragments.
  surface_link = seg.link_mm;
  {
    std::vector<int> rest;
    for (int i = 0; i < n; ++i)
      if (off_plane[i]) rest.push_back(i);
    if (rest.size() >= 100) {
      seg.surface_spacing_mm = OwnSpacing(s, rest);
      if (o.link_spacings * seg.surface_spacing_mm > surface_link) {
        surface_link = o.link_spacings * seg.surface_spacing_mm;
        a.Note("the points off the planes are sparser than the scene (spacing " + Fixed(seg.surface_spacing_mm, 2) +
               " mm over " + std::to_string(rest.size()) + " points): the surfaces are linked at " + Fixed(surface_link, 2) +
               " mm (" + Fixed(o.link_spacings, 1) + " of their spacings)");
      }
    }
  }
  std::vector<std::vector<int>>& parts = a.parts;
  parts = Components(s, off_plane, surface_link);
  std::vector<PointClass>& label = a.label;
  label.assign(n, PointClass::kClutter);
  for (int i = 0; i < n; ++i)
    if (plane_of[i] >= 0) label[i] = PointClass::kPlane;
  int& mirror_part = a.mirror_part;
  for (std::size_t k = 0; k < parts.size() && k < 5; ++k) {
    if (parts[k].size() < 100) break;
    Eigen::Vector3d nrm;
    double off, extent;
    FitPlane(s.P, parts[k], &nrm, &off);
    const double bend = Bend(s.P, parts[k], nrm, off, &extent);
    // A dome, or a sector of one, spreads across the largest plane (bench or
    // ring top); a wall of the ring (a curved strip) stands up from it.
    if (bend > 0.5 * seg.plane_band_mm && !seg.planes.empty() && std::abs(nrm.dot(seg.planes[0].normal)) < std::cos(M_PI / 4)) {
      a.Note("a curved surface of " + std::to_string(parts[k].size()) + " points stands up from plane 0 (its normal " +
             Fixed(std::acos(std::abs(nrm.dot(seg.planes[0].normal))) * 180 / M_PI, 0) +
             " deg from the plane's): a wall, not the mirror");
      continue;
    }
    if (bend > 0.5 * seg.plane_band_mm) {
      mirror_part = static_cast<int>(k);
      a.Note("mirror: the largest curved connected surface, " + std::to_string(parts[k].size()) + " points (" +
             Fixed(100.0 * parts[k].size() / n, 1) + " %), " + Fixed(extent, 0) + " mm across, bend " +
             Fixed(bend, 2) + " mm" + (k ? "; " + std::to_string(k) + " larger flat part(s) passed over" : ""));
      break;
    }
  }
  if (mirror_part < 0)
    throw Error("segmentation: no curved surface found (" + std::to_string(seg.planes.size()) + " planes, " +
                std::to_string(parts.size()) + " other parts): is the mirror in the scans? Crop closer to it");
  // The mirror at its own spacing: sampled more sparsely than the other
  // surfaces, its part found above may be one fragment of it. Parts linked at
  // a larger radius are unions of these, so the one holding the fragment
  // holds all of it.
  {
    const double mirror_spacing = OwnSpacing(s, parts[mirror_part]);
    if (o.link_spacings * mirror_spacing > surface_link) {
      const int seed_point = parts[mirror_part].front();
      const std::size_t before = parts[mirror_part].size();
      surface_link = o.link_spacings * mirror_spacing;
      parts = Components(s, off_plane, surface_link);
      for (std::size_t k = 0; k < parts.size(); ++k)
        if (std::find(parts[k].begin(), parts[k].end(), seed_point) != parts[k].end()) mirror_part = static_cast<int>(k);
      a.Note("the mirror is sampled more sparsely (spacing " + Fixed(mirror_spacing, 2) + " mm among its " +
             std::to_string(before) + " points): linked at " + Fixed(surface_link, 2) + " mm it holds " +
             std::to_string(parts[mirror_part].size()) + " points");
    }
  }
  seg.surface_link_mm = surface_link;
  for (int i : parts[mirror_part]) label[i] = PointClass::kMirror;
  a.mirror = parts[mirror_part];
}

// Points linked to the mirror that are off its smooth surface: at sparse
// sampling the link radius reaches stray points of the ring top, bolts and
// the step wall, which would otherwise move the rim outwards by the ring's
// width. When a sphere describes the mirror (robust rms within the band),
// points farther from it than max(band, 4 robust sigmas) are clutter.
void KeepSmoothSurface(Analysis& a) {
  const Sample& s = a.s;
  const int n = a.n;
  Segmentation& seg = a.seg;
  std::vector<int>& mirror = a.mirror;
  Sphere& dome = a.dome;
  double& limit = a.limit;
  a.dome_fitted = RobustSphere(s.P, mirror, &dome) && dome.sigma <= seg.plane_band_mm;
  if (a.dome_fitted) {
    limit = std::max(seg.plane_band_mm, 4 * dome.sigma);
    // On the sphere, and connected: a wall of the ring crosses the sphere's
    // continuation beyond the rim in a band of its own.
    std::vector<char> near(n, 0);
    for (int i : mirror) near[i] = std::abs((s.P.row(i).transpose() - dome.center).norm() - dome.radius) <= limit;
    std::vector<int> on = Components(s, near, a.surface_link).front();
    std::vector<char> keep(n, 0);
    for (int i : on) keep[i] = 1;
    for (int i : mirror)
      if (!keep[i]) a.label[i] = PointClass::kClutter;
    std::sort(on.begin(), on.end());
    seg.mirror_sphere_sigma_mm = dome.sigma;
    seg.mirror_off_surface = static_cast<long long>(mirror.size() - on.size());
    a.Note("mirror surface: robust best-fit sphere R " + Fixed(dome.radius, 1) + " mm, rms " + Fixed(dome.sigma, 3) +
           " mm (within the band); " + std::to_string(mirror.size() - on.size()) + " linked points farther than " +
           Fixed(limit, 3) + " mm from it, or not connected to the largest part near it, are clutter");
    mirror = std::move(on);
  } else {
    a.Note("mirror surface: no sphere within the band (robust rms " + Fixed(dome.sigma, 3) +
           " mm): every linked point is kept");
  }
}

// 4. The flat clamp region: the plane the mirror touches most; its normal is
// the axis, and the bench the farthest plane parallel to it.
void FindClampRegion(Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const std::vector<int>& mirror = a.mirror;
  const std::vector<int>& plane_of = a.plane_of;
  const double surface_link = a.surface_link;
  auto count_contacts = [&](const std::vector<int>& from) {
    std::vector<long long> c(seg.planes.size(), 0);
    std::vector<int> touch(from.size(), -1);
    tbb::parallel_for(std::size_t(0), from.size(), [&](std::size_t m) {
      std::vector<int> nb;
      s.index->WithinRadius(s.P.row(from[m]).transpose(), surface_link, &nb, 32);
      for (auto j : nb)
        if (plane_of[j] >= 0) {
          touch[m] = plane_of[j];
          break;
        }
    });
    for (int t : touch)
      if (t >= 0) ++c[t];
    return c;
  };
  // The smooth surface's own contacts first (where the dome meets the flange
  // or ring top); else those of the whole linked part, as a step wall joins
  // the dome to a ring top above it.
  std::vector<long long> contacts = count_contacts(mirror);
  if (std::all_of(contacts.begin(), contacts.end(), [](long long c) { return c == 0; }))
    contacts = count_contacts(a.parts[a.mirror_part]);
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (int i : mirror) mc += s.P.row(i).transpose();
  mc = mc / static_cast<double>(mirror.size()) + s.origin;
  for (std::size_t k = 0; k < seg.planes.size(); ++k) {
    seg.planes[k].mirror_contacts = contacts[k];
    if (contacts[k] > 0 && (seg.clamp_plane < 0 || contacts[k] > contacts[seg.clamp_plane]))
      seg.clamp_plane = static_cast<int>(k);
  }
  Eigen::Vector3d axis;
  Eigen::Vector3d& plane_point = a.plane_point;
  plane_point = mc;
  if (seg.clamp_plane >= 0) {
    ScenePlane& cp = seg.planes[seg.clamp_plane];
    // +axis out of the reflective side: away from the centre of the dome's
    // sphere when one was fitted (a shallow dome's centroid may lie below a
    // ring top that stands above its rim), else towards the mirror's centroid.
    const bool away = a.dome_fitted ? cp.normal.dot(mc - (a.dome.center + s.origin)) > 0 : cp.normal.dot(mc) + cp.offset > 0;
    if (!away) cp.normal = -cp.normal, cp.offset = -cp.offset;
    cp.role = "clamp";
    axis = cp.normal;
    plane_point = mc - (cp.normal.dot(mc) + cp.offset) * cp.normal;
    a.Note("flat clamp region: plane " + std::to_string(seg.clamp_plane) + ", touched by " +
           std::to_string(contacts[seg.clamp_plane]) + " mirror points (most of any plane); axis = its normal");
    // The bench: the farthest plane parallel to it on the far side from the mirror.
    int bench = -1;
    double lowest = 0;
    for (std::size_t k = 0; k < seg.planes.size(); ++k) {
      if (static_cast<int>(k) == seg.clamp_plane || std::abs(seg.planes[k].normal.dot(axis)) < 0.99) continue;
      const double h = axis.dot(-seg.planes[k].offset * seg.planes[k].normal) - axis.dot(plane_point);
      if (h < lowest) lowest = h, bench = static_cast<int>(k);
    }
    if (bench >= 0) {
      seg.planes[bench].role = "bench";
      a.Note("bench: plane " + std::to_string(bench) + ", " + Fixed(-lowest, 1) + " mm below the clamp region, parallel to it");
    }
  } else {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : mirror) {
      const Eigen::Vector3d d = s.P.row(i).transpose() + s.origin - mc;
      cov += d * d.transpose();
    }
    axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    if (axis.z() < 0) axis = -axis;
    a.Note("no plane touches the mirror: axis = the mirror's least-variance direction (no rim from a clamp region)");
  }
  seg.axis = axis;
}

// 5. Rim: circle through the outermost mirror points per azimuth.
void RimFromOutermostPoints(Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const std::vector<int>& mirror = a.mirror;
  const Eigen::Vector3d& axis = seg.axis;
  const Eigen::Vector3d& plane_point = a.plane_point;
  double& r_boundary = a.r_boundary;
  double& depth = a.depth;
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector2d> uv(mirror.size());
  for (std::size_t m = 0; m < mirror.size(); ++m) {
    const Eigen::Vector3d d = s.P.row(mirror[m]).transpose() + s.origin - plane_point;
    uv[m] = Eigen::Vector2d(d.dot(e1), d.dot(e2));
  }
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : uv) centroid += p;
  centroid /= static_cast<double>(uv.size());
  const int bins = 180;
  constexpr int kTop = 6;  // outermost points kept per bin
  // The kTop outermost points of each azimuth bin about c, outermost first.
  auto outermost = [&](const Eigen::Vector2d& c) {
    std::vector<std::vector<std::pair<double, Eigen::Vector2d>>> top(bins);
    for (const auto& p : uv) {
      const Eigen::Vector2d d = p - c;
      const int b = std::clamp(static_cast<int>((std::atan2(d.y(), d.x()) + M_PI) / (2 * M_PI) * bins), 0, bins - 1);
      auto& t = top[b];
      const double r = d.norm();
      if (t.size() == kTop && r <= t.back().first) continue;
      t.insert(std::upper_bound(t.begin(), t.end(), r, [](double v, const auto& e) { return v > e.first; }),
               std::make_pair(r, p));
      if (t.size() > kTop) t.pop_back();
    }
    return top;
  };
  // Passes of binning about the last centre, trimming and refitting.
  // With `anchor` > 0 (a circle of that radius about c is known), bins whose
  // outermost points lie farther than `anchor_tol` from the last circle are
  // left out before each fit: about the centre of a sector, the bins outside
  // it hold only points near the centre.
  auto fit_from = [&](Eigen::Vector2d c, double anchor, double anchor_tol, double* r_out, double* rms_out,
                      double* depth_out) {
    double rim_rms = 0, r_found = anchor, d_found = 0;
    for (int pass = 0; pass < 4; ++pass) {
      const auto top = outermost(c);
      std::vector<Eigen::Vector2d> edge;
      std::vector<double> gap;  // mean radial gap between the 2nd and the 6th outermost (-1: fewer points)
      for (int b = 0; b < bins; ++b)
        if (top[b].size() >= 2 && (anchor <= 0 || std::abs(top[b][1].first - r_found) < anchor_tol)) {
          edge.push_back(top[b][1].second);  // the second outermost: one stray point does not move it
          gap.push_back(top[b].size() == kTop ? (top[b][1].first - top[b][kTop - 1].first) / (kTop - 2) : -1.0);
        }
      if (edge.size() < 8) break;
      // Trim bins far inside the rest (drop-outs at the rim, missing coverage).
      double r = 0;
      Eigen::Vector2d cc = c;
      FitCircle(edge, &cc, &r);
      std::vector<double> res;
      for (const auto& p : edge) res.push_back((p - cc).norm() - r);
      const double med = Quantile(res, 0.5);
      std::vector<double> dev;
      for (double v : res) dev.push_back(std::abs(v - med));
      const double mad = std::max(1.4826 * Quantile(dev, 0.5), seg.spacing_mm * 0.1);
      std::vector<Eigen::Vector2d> kept;
      std::vector<double> gaps;
      for (std::size_t k = 0; k < edge.size(); ++k)
        if (std::abs(res[k] - med) < 3 * mad) {
          kept.push_back(edge[k]);
          if (gap[k] >= 0) gaps.push_back(gap[k]);
        }
      if (kept.size() < 8) break;
      FitCircle(kept, &cc, &r);
      double sse = 0;
      for (const auto& p : kept) sse += std::pow((p - cc).norm() - r, 2);
      rim_rms = std::sqrt(sse / kept.size());
      // Points spread evenly over the surface lie, in a bin, at radial gaps of
      // mean g; the second outermost is then about 2 g inside the edge (g from
      // the median: a drop-out at the edge widens a few bins' gaps). Added to
      // a rim from the outermost points (below).
      d_found = gaps.empty() ? 0.0 : 2 * Quantile(gaps, 0.5) / 0.918;
      c = cc, r_found = r;
    }
    *r_out = r_found, *rms_out = rim_rms, *depth_out = d_found;
    return c;
  };
  double rim_rms = 0;
  Eigen::Vector2d c = fit_from(centroid, 0, 0, &r_boundary, &rim_rms, &depth);
  // A partial scan sees a sector of the mirror: about its centroid, half the
  // azimuths end on the sector's straight cut edges. Start again from the
  // circle that most outermost points share and that holds the footprint.
  // Only for a dome (a sphere describes it): the outline of a saddle's
  // sector rises and falls, and its rim then comes from the clamp ring.
  if (a.dome_fitted && r_boundary > 0 && rim_rms > 0.02 * r_boundary) {
    std::vector<Eigen::Vector2d> edge;
    for (const auto& t : outermost(centroid))
      if (t.size() >= 2) edge.push_back(t[1].second);
    Eigen::Vector2d c0;
    double r0 = 0, r1 = 0, rms1 = 0, depth1 = 0;
    const double tol = std::max(3 * seg.spacing_mm, 1.0);
    if (internal::BoundaryCircle(edge, uv, tol, &c0, &r0)) {
      const Eigen::Vector2d c1 = fit_from(c0, r0, 2 * tol, &r1, &rms1, &depth1);
      if (r1 > 0 && std::abs(r1 - r0) < 2 * tol && rms1 <= 0.02 * r1) {
        a.Note("the outermost points about the mirror's centroid are no circle (fit rms " + Fixed(rim_rms, 2) +
               " mm): a sector of the mirror; the rim circle that most of them share and that holds the footprint "
               "has its centre " + Fixed((c1 - centroid).norm(), 1) + " mm from the centroid");
        c = c1, r_boundary = r1, rim_rms = rms1, depth = depth1;
      }
    }
  }
  seg.rim_boundary_radius_mm = r_boundary;
  seg.rim_fit_rms_mm = rim_rms;
  seg.rim_center = plane_point + c.x() * e1 + c.y() * e2;
  seg.rim_radius_mm = r_boundary;
  seg.rim_method = r_boundary > 0 ? "boundary" : "none";
  seg.has_rim = r_boundary > 0;
  if (seg.has_rim && rim_rms > 0.02 * r_boundary) {
    a.Note("the outermost mirror points are no circle (fit rms " + Fixed(rim_rms, 2) + " mm > 2 % of the radius " +
           Fixed(r_boundary, 1) + " mm): no round rim, the aperture comes from the mirror's footprint");
    seg.has_rim = false;
    seg.rim_method = "none";
  }
  if (seg.has_rim)
    a.Note("rim from the outermost mirror points in " + std::to_string(bins) + " azimuth bins: radius " +
           Fixed(r_boundary, 2) + " mm (the second outermost per bin; expected about " + Fixed(depth, 2) +
           " mm inside the edge at this sampling: twice the median radial gap of the outermost points), circle-fit rms " +
           Fixed(rim_rms, 2) + " mm");
}

// A flange too narrow for RANSAC is still a flat level: the linked points
// off the sphere near the boundary, when they share one height. Returns its
// plane id, or -1.
int FindNarrowFlange(Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const Eigen::Vector3d& axis = seg.axis;
  const Sphere& dome = a.dome;
  const double r_boundary = a.r_boundary, surface_link = a.surface_link;
  const ScenePlane& clamp = seg.planes[seg.clamp_plane];
  std::vector<double> heights;
  for (int i : a.parts[a.mirror_part]) {
    const Eigen::Vector3d p = s.P.row(i).transpose();
    if (std::abs((p - dome.center).norm() - dome.radius) <= 2 * seg.plane_band_mm) continue;
    const Eigen::Vector3d d = p + s.origin - seg.rim_center;
    const double r = (d - d.dot(axis) * axis).norm();
    if (r > r_boundary - surface_link && r < r_boundary + surface_link)
      heights.push_back(clamp.normal.dot(p + s.origin) + clamp.offset);
  }
  if (heights.size() >= 20) {
    const double h = Quantile(heights, 0.5);
    std::vector<double> dev;
    for (double v : heights) dev.push_back(std::abs(v - h));
    if (Quantile(dev, 0.5) < 0.5 * seg.plane_band_mm) {
      ScenePlane flange = clamp;
      flange.offset = clamp.offset - h;
      flange.points = static_cast<long long>(heights.size());
      flange.role = "flange";
      seg.planes.push_back(flange);
      a.Note("plane " + std::to_string(seg.planes.size() - 1) + " (flange): " + std::to_string(heights.size()) +
             " points linked to the mirror off its sphere near the boundary share one height, " + Fixed(h, 2) +
             " mm from the clamp plane (median deviation below half the band)");
      return static_cast<int>(seg.planes.size()) - 1;
    }
  }
  return -1;
}

// Where the mirror meets the clamp plane, the best-fit sphere cut by that
// plane gives the rim without the band's inward bias. A ring with a flange
// and a step has two flat levels parallel to it: the dome meets the one
// whose cut agrees with the outermost points (the clamp plane is tried first).
// Only for a rim from the outermost points and a clamp plane.
void RimWhereTheSphereMeetsAPlane(Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const std::vector<int>& mirror = a.mirror;
  const Eigen::Vector3d& axis = seg.axis;
  const double r_boundary = a.r_boundary, limit = a.limit;
  if (seg.has_rim && seg.clamp_plane >= 0) {
    Eigen::MatrixXd A(mirror.size(), 4);
    Eigen::VectorXd b(mirror.size());
    for (std::size_t m = 0; m < mirror.size(); ++m) {
      const Eigen::Vector3d p = s.P.row(mirror[m]).transpose();
      A.row(m) << p.x(), p.y(), p.z(), 1.0;
      b[m] = -p.squaredNorm();
    }
    const Eigen::Vector4d q = A.colPivHouseholderQr().solve(b);
    const Eigen::Vector3d sc = -q.head<3>() / 2;
    const double R = std::sqrt(std::max(0.0, sc.squaredNorm() - q[3]));
    double sse = 0;
    for (int i : mirror) sse += std::pow((s.P.row(i).transpose() - sc).norm() - R, 2);
    const double sphere_rms = std::sqrt(sse / mirror.size());
    const Eigen::Vector3d scw = sc + s.origin;
    std::vector<int> levels{seg.clamp_plane};
    for (int k = 0; k < static_cast<int>(seg.planes.size()); ++k)
      if (k != seg.clamp_plane && std::abs(seg.planes[k].normal.dot(axis)) > 0.99 && seg.planes[k].role != "bench")
        levels.push_back(k);
    if (a.dome_fitted) {
      const int flange = FindNarrowFlange(a);
      if (flange >= 0) levels.insert(levels.begin() + 1, flange);
    }
    bool met = false;
    for (int k : levels) {
      const ScenePlane& cp = seg.planes[k];
      const double dist = cp.normal.dot(scw) + cp.offset;
      if (!(R > std::abs(dist))) continue;
      const double r_sp = std::sqrt(R * R - dist * dist);
      const double slope = r_sp / std::abs(dist);  // tan of the surface slope at the rim
      const double bias = seg.plane_band_mm / std::max(slope, 1e-3) + 2 * seg.spacing_mm;
      if (k == seg.clamp_plane) seg.rim_sphere_radius_mm = r_sp;
      const Eigen::Vector3d foot = scw - dist * cp.normal;
      const Eigen::Vector3d dc = foot - seg.rim_center;
      const double shift = (dc - dc.dot(axis) * axis).norm();
      const std::string which = k == seg.clamp_plane ? "the clamp plane" : "plane " + std::to_string(k);
      // Points of a flat level within `limit` of the sphere reach limit /
      // slope beyond the rim: the outermost points may lie that far out.
      const double outward = limit / std::max(slope, 1e-3) + 2 * seg.spacing_mm;
      if (sphere_rms < 10 * seg.plane_band_mm && r_sp >= r_boundary - outward &&
          r_sp - r_boundary <= bias && shift <= bias) {
        seg.rim_radius_mm = r_sp;
        seg.rim_sphere_radius_mm = r_sp;
        seg.rim_center = foot;
        seg.rim_method = "sphere-plane";
        seg.rim_plane = k;
        a.Note("rim where the mirror meets " + which + ": best-fit sphere (R " + Fixed(R, 1) + " mm, rms " +
               Fixed(sphere_rms, 3) + " mm) cut by the plane, radius " + Fixed(r_sp, 2) + " mm; agrees with the " +
               "outermost points within the band's inward bias " + Fixed(bias, 2) + " mm (centres " + Fixed(shift, 2) +
               " mm apart)");
        met = true;
        break;
      }
      a.Note("the best-fit sphere (R " + Fixed(R, 1) + " mm, rms " + Fixed(sphere_rms, 3) + " mm) cuts " + which +
             " at radius " + Fixed(r_sp, 2) + " mm, centre " + Fixed(shift, 2) + " mm off, which disagrees " +
             "with the outermost points by more than " + Fixed(bias, 2) + " mm: the mirror does not meet it there");
    }
    if (!met) a.Note("the mirror meets no flat level where the sphere cuts it: the rim is the outermost points");
  }
}

// A rim from the outermost points moved to the edge; mirror points beyond
// the rim (bolts or walls linked to it) are clutter.
void FinishRim(Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const Eigen::Vector3d& axis = seg.axis;
  const double r_boundary = a.r_boundary, depth = a.depth;
  // A rim from the outermost points lies where the points end, about `depth`
  // inside the edge: on fused scans at a twentieth of the points 2.3-9.2 mm,
  // and the rim then came out 2.3-8.9 mm small, so the fit's aperture ended
  // inside the figures' region.
  if (seg.has_rim && seg.rim_method == "boundary" && depth > 0) {
    seg.rim_radius_mm = r_boundary + depth;
    a.Note("rim radius " + Fixed(seg.rim_radius_mm, 2) + " mm: the outermost points' circle plus their expected depth " +
           Fixed(depth, 2) + " mm inside the edge");
  }
  // Mirror points beyond the rim (bolts or walls linked to it) are clutter.
  if (seg.has_rim) {
    long long dropped = 0;
    for (int i : a.mirror) {
      const Eigen::Vector3d d = s.P.row(i).transpose() + s.origin - seg.rim_center;
      if ((d - d.dot(axis) * axis).norm() > seg.rim_radius_mm + a.surface_link) a.label[i] = PointClass::kClutter, ++dropped;
    }
    if (dropped) a.Note(std::to_string(dropped) + " analysed points linked to the mirror beyond the rim are clutter");
  }
}

// Every input point takes the class of its nearest analysed point.
void LabelAllPoints(const Points& all, Analysis& a) {
  const Sample& s = a.s;
  Segmentation& seg = a.seg;
  const Eigen::Index N = a.N;
  const std::vector<PointClass>& label = a.label;
  const std::vector<int>& plane_of = a.plane_of;
  seg.labels.assign(static_cast<std::size_t>(N), PointClass::kClutter);
  seg.plane_of.assign(static_cast<std::size_t>(N), -1);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, N, 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index i = r.begin(); i < r.end(); ++i) {
      const Eigen::Vector3d p = all.row(i).transpose() - s.origin;
      int nb = 0;
      double d2 = 0;
      if (!s.index->Nearest(p, &nb, &d2)) continue;
      // Farther than the link radius from everything analysed: a stray point.
      if (d2 > seg.link_mm * seg.link_mm) continue;
      seg.labels[i] = label[nb];
      seg.plane_of[i] = plane_of[nb];
    }
  });
  for (Eigen::Index i = 0; i < N; ++i) {
    if (seg.labels[i] == PointClass::kMirror) ++seg.mirror_points;
    else if (seg.labels[i] == PointClass::kPlane) ++seg.plane_points;
    else ++seg.clutter_points;
  }
  a.Note("classes of all " + std::to_string(N) + " points: mirror " + std::to_string(seg.mirror_points) + ", planes " +
         std::to_string(seg.plane_points) + ", clutter " + std::to_string(seg.clutter_points));
}

}  // namespace

void SegmentOptions::Check() const {
  auto fail = [](const std::string& f, double v, const std::string& rule) {
    throw Error("segment." + f + " = " + std::to_string(v) + ": " + rule);
  };
  if (sample < 1000) fail("sample", sample, "must be >= 1000");
  if (!(plane_sigmas >= 1)) fail("plane_sigmas", plane_sigmas, "must be >= 1");
  if (max_planes < 0) fail("max_planes", max_planes, "must be >= 0");
  if (!(min_plane_share > 0 && min_plane_share < 1)) fail("min_plane_share", min_plane_share, "must be in (0, 1)");
  if (!(link_spacings >= 1)) fail("link_spacings", link_spacings, "must be >= 1");
  if (threads < 0) fail("threads", threads, "must be >= 0 (0: all cores)");
}

Segmentation SegmentScene(const Points& all, const SegmentOptions& o) {
  o.Check();
  const Eigen::Index N = all.rows();
  if (N < 1000) throw Error("segmentation: only " + std::to_string(N) + " points in the scene (need >= 1000)");
  Analysis a(o);
  DrawSample(all, a);
  MeasureNoise(a);
  FindPlanes(a);
  FindMirror(a);
  KeepSmoothSurface(a);
  FindClampRegion(a);
  RimFromOutermostPoints(a);
  RimWhereTheSphereMeetsAPlane(a);
  FinishRim(a);
  LabelAllPoints(all, a);
  return std::move(a.seg);
}

}  // namespace anamorph::scan
