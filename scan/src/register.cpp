// Fine registration: point-to-plane ICP of each scan against the scans
// placed before it and a joint Gauss-Newton refinement of all poses, both on
// the same correspondences, computed in parallel over fixed blocks of points.
#include "anamorph/scan/register.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <thread>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/clean.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/point_index.h"
#include "threads.h"

namespace anamorph::scan {
namespace {

Eigen::Isometry3d RotZ(double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d Translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

struct Prepared {
  Points P, N;                // downsampled, own frame
  Eigen::Vector3d centroid;   // own frame
  std::unique_ptr<PointIndex> index;  // of P
};

// Point-to-plane correspondences of scan i's points in scan j at the current poses.
struct Accumulator {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  std::vector<Eigen::Matrix<double, 6, 6>> own;  // per-scan Hessian about its centroid, rotation scaled
  std::vector<double> sse;
  std::vector<int> count;
  std::vector<std::vector<double>> pair_sse;
  std::vector<std::vector<int>> pair_count;
  std::vector<std::vector<int>> pair_markers;          // shared markers of scans i < j
  std::vector<std::vector<double>> pair_marker_sse;    // their squared distances, mm^2
};

// Marker ids shared by two scans: (index in a, index in b).
std::vector<std::pair<int, int>> SharedMarkers(const std::vector<Marker>& a, const std::vector<Marker>& b) {
  std::vector<std::pair<int, int>> out;
  for (std::size_t x = 0; x < a.size(); ++x)
    for (std::size_t y = 0; y < b.size(); ++y)
      if (a[x].id == b[y].id) out.emplace_back(static_cast<int>(x), static_cast<int>(y));
  return out;
}

// One block of work: points [begin, end) of scan i against scan j.
struct Partial {
  int i = 0, j = 0;
  Eigen::Index begin = 0, end = 0;
  Eigen::Matrix<double, 6, 6> JJ = Eigen::Matrix<double, 6, 6>::Zero(), own = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Jr = Eigen::Matrix<double, 6, 1>::Zero();
  double sse = 0;
  int count = 0;
};

// A pair term of the Gauss-Newton system: scan i against scan j, with the
// Jacobian taken for scan i's increment (scan j's is its negative).
void AddPairTerm(int i, int j, const Eigen::Matrix<double, 6, 6>& JJ, const Eigen::Matrix<double, 6, 1>& Jr, Accumulator* acc) {
  acc->H.block<6, 6>(6 * i, 6 * i) += JJ;
  acc->H.block<6, 6>(6 * j, 6 * j) += JJ;
  acc->H.block<6, 6>(6 * i, 6 * j) -= JJ;
  acc->H.block<6, 6>(6 * j, 6 * i) -= JJ;
  acc->g.segment<6>(6 * i) += Jr;
  acc->g.segment<6>(6 * j) -= Jr;
}

// The point-to-plane rows: blocks of a fixed size, summed in a fixed order
// afterwards, so the result does not depend on the number of threads. Each
// scan's own Hessian is about its centre at the current pose, its rotation
// scaled by its rms radius.
void AccumulateSurfaces(const std::vector<std::unique_ptr<Prepared>>& prep, const std::vector<Eigen::Isometry3d>& pose,
                        const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& centre,
                        const std::vector<double>& scale, double max_distance, double max_plane_distance, int moving,
                        Accumulator* acc) {
  const int n = static_cast<int>(prep.size());
  const double max_d2 = max_distance * max_distance;
  constexpr Eigen::Index kBlock = 4096;
  std::vector<Partial> parts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j || (moving >= 0 && (i != moving || j > moving))) continue;
      for (Eigen::Index b = 0; b < prep[i]->P.rows(); b += kBlock) {
        Partial p;
        p.i = i, p.j = j, p.begin = b, p.end = std::min(prep[i]->P.rows(), b + kBlock);
        parts.push_back(p);
      }
    }
  tbb::parallel_for(std::size_t{0}, parts.size(), [&](std::size_t t) {
    Partial& part = parts[t];
    const Prepared& a = *prep[part.i];
    const Prepared& b = *prep[part.j];
    const Eigen::Isometry3d j_from_i = pose[part.j].inverse() * pose[part.i];
    for (Eigen::Index k = part.begin; k < part.end; ++k) {
      const Eigen::Vector3d pj = j_from_i * Eigen::Vector3d(a.P.row(k).transpose());
      int nn = 0;
      double d2 = 0;
      if (!b.index->Nearest(pj, &nn, &d2) || d2 > max_d2) continue;
      const Eigen::Vector3d q = b.P.row(nn).transpose();
      const Eigen::Vector3d nq = b.N.row(nn).transpose();
      const double r = nq.dot(pj - q);
      if (std::abs(r) > max_plane_distance) continue;
      const Eigen::Vector3d x = pose[part.i] * Eigen::Vector3d(a.P.row(k).transpose());
      const Eigen::Vector3d m = pose[part.j].linear() * nq;
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = (x - origin).cross(m);
      J.tail<3>() = m;
      part.JJ += J * J.transpose();
      part.Jr += J * r;
      Eigen::Matrix<double, 6, 1> Jo;
      Jo.head<3>() = (x - centre[part.i]).cross(m) / scale[part.i];
      Jo.tail<3>() = m;
      part.own += Jo * Jo.transpose();
      part.sse += r * r;
      ++part.count;
    }
  });
  for (const Partial& p : parts) {
    const int i = p.i, j = p.j;
    AddPairTerm(i, j, p.JJ, p.Jr, acc);
    acc->own[i] += p.own;
    acc->sse[i] += p.sse;
    acc->count[i] += p.count;
    acc->pair_sse[i][j] += p.sse;
    acc->pair_count[i][j] += p.count;
  }
}

// Shared markers add three point-to-point rows each (one per axis), weighted
// by (surface sigma / marker_sigma_mm)^2, the surface sigma being the current
// RMS point-to-plane residual.
void AccumulateMarkers(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& pose,
                       const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& centre,
                       const std::vector<double>& scale, double max_plane_distance, double marker_sigma_mm,
                       Accumulator* acc) {
  const int n = static_cast<int>(scans.size());
  double sse = 0;
  long long count = 0;
  for (int i = 0; i < n; ++i) sse += acc->sse[i], count += acc->count[i];
  const double surface_sigma = std::max(count ? std::sqrt(sse / count) : max_plane_distance, 0.01);
  const double w = std::pow(surface_sigma / marker_sigma_mm, 2);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (const auto& [a, b] : SharedMarkers(scans[i].markers, scans[j].markers)) {
        const Eigen::Vector3d xi = pose[i] * scans[i].markers[a].p, xj = pose[j] * scans[j].markers[b].p;
        const Eigen::Vector3d x = (xi + xj) / 2, r = xi - xj;
        for (int axis = 0; axis < 3; ++axis) {
          const Eigen::Vector3d m = Eigen::Vector3d::Unit(axis);
          Eigen::Matrix<double, 6, 1> J;
          J.head<3>() = (x - origin).cross(m);
          J.tail<3>() = m;
          AddPairTerm(i, j, w * J * J.transpose(), w * J * r[axis], acc);
          for (int k : {i, j}) {
            Eigen::Matrix<double, 6, 1> Jo;
            Jo.head<3>() = (x - centre[k]).cross(m) / scale[k];
            Jo.tail<3>() = m;
            acc->own[k] += w * Jo * Jo.transpose();
          }
        }
        ++acc->pair_markers[i][j];
        acc->pair_marker_sse[i][j] += r.squaredNorm();
      }
}

// The Gauss-Newton system of all poses about `origin`: point-to-plane rows of
// every scan against every other, then the shared markers. With `moving` >= 0
// only that scan's points against the scans before it count (the sequential
// fine step), without markers.
void Accumulate(const std::vector<std::unique_ptr<Prepared>>& prep, const std::vector<PointCloud>& scans,
                const std::vector<Eigen::Isometry3d>& pose, const Eigen::Vector3d& origin, double max_distance,
                double max_plane_distance, double marker_sigma_mm, Accumulator* acc, int moving = -1) {
  const int n = static_cast<int>(prep.size());
  acc->H = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  acc->g = Eigen::VectorXd::Zero(6 * n);
  acc->own.assign(n, Eigen::Matrix<double, 6, 6>::Zero());
  acc->sse.assign(n, 0.0);
  acc->count.assign(n, 0);
  acc->pair_sse.assign(n, std::vector<double>(n, 0.0));
  acc->pair_count.assign(n, std::vector<int>(n, 0));
  acc->pair_markers.assign(n, std::vector<int>(n, 0));
  acc->pair_marker_sse.assign(n, std::vector<double>(n, 0.0));
  std::vector<Eigen::Vector3d> centre(n);
  std::vector<double> scale(n);
  for (int i = 0; i < n; ++i) {
    const Prepared& a = *prep[i];
    centre[i] = pose[i] * a.centroid;
    double scale2 = 0;
    for (Eigen::Index k = 0; k < a.P.rows(); ++k)
      scale2 += (pose[i] * Eigen::Vector3d(a.P.row(k).transpose()) - centre[i]).squaredNorm();
    scale[i] = std::max(std::sqrt(scale2 / std::max<Eigen::Index>(a.P.rows(), 1)), 1e-9);
  }
  AccumulateSurfaces(prep, pose, origin, centre, scale, max_distance, max_plane_distance, moving, acc);
  if (moving < 0) AccumulateMarkers(scans, pose, origin, centre, scale, max_plane_distance, marker_sigma_mm, acc);
}

Eigen::Isometry3d Increment(const Eigen::Matrix<double, 6, 1>& xi, const Eigen::Vector3d& origin) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  const double angle = xi.head<3>().norm();
  if (angle > 0) D.linear() = Eigen::AngleAxisd(angle, xi.head<3>() / angle).toRotationMatrix();
  D.translation() = xi.tail<3>();
  return Translation(origin) * D * Translation(-origin);
}


// Fixture points of a scan mapped by `T` into the frame of fixture `f`:
// everything outside the ring opening (bench, flange, ring top, bolts,
// blocks, objects on the bench). The height images keep the flat cells and
// take as features those that stand out of the symmetric profile.
Points FixtureFeatures(const PointCloud& scan, const Eigen::Isometry3d& T, const Fixture& f) {
  std::vector<Eigen::Vector3d> kept;
  for (Eigen::Index r = 0; r < scan.P.rows(); ++r) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(scan.P.row(r).transpose());
    if (f.has_ring && std::hypot(p.x(), p.y()) < f.ring_inner_radius_mm + 2) continue;
    kept.push_back(p);
  }
  Points F(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t r = 0; r < kept.size(); ++r) F.row(r) = kept[r].transpose();
  return F;
}

// The quality test of every registered pair. Shared surface alone proves
// little: a dome and a plain ring slide onto each other under any rotation
// about their axis, so a pair links two scans only when
//  - shared surface: at least min_overlap of either scan's points lie within
//    the joint distance of the other's surface at the final poses;
//  - no contradiction: of the fixture feature cells both scans see at the
//    final poses (bolts, blocks and objects against the other's bench, flange
//    and ring top), at most max_fixture_disagreement disagree (and never 2 or
//    more above that share);
//  - the motion the surfaces leave free is fixed by evidence of its own: at
//    least 3 shared markers; or scans exported in one frame; or at least
//    min_fixture_cells agreeing fixture cells, at the final poses or in the
//    rotation search that placed the later scan; or a pose Hessian so well
//    conditioned (eigenvalue ratio >= well_conditioned for both scans) that
//    the surface itself fixes all six degrees of freedom.
// Every scan must be linked to the first; the refusal names each scan that is
// not, with the evidence of its best pair.
void CheckOverlap(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures,
                  const std::vector<std::unique_ptr<Prepared>>& prep, const Accumulator& acc,
                  const RegistrationOptions& o, RegistrationSummary* sum) {
  const int n = static_cast<int>(scans.size());
  const Fixture& f0 = fixtures[0];
  std::vector<Points> features(n);
  for (int i = 0; i < n; ++i)
    if (f0.has_bench && fixtures[i].has_bench) features[i] = FixtureFeatures(scans[i], f0.fixture_from_scan * sum->first_from_scan[i], f0);
  std::vector<int> parent(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  sum->pairs.clear();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      PairResidual pr;
      pr.i = i, pr.j = j;
      pr.correspondences = acc.pair_count[i][j];
      pr.overlap = static_cast<double>(acc.pair_count[i][j]) / std::max<Eigen::Index>(prep[i]->P.rows(), 1);
      pr.reverse_overlap = static_cast<double>(acc.pair_count[j][i]) / std::max<Eigen::Index>(prep[j]->P.rows(), 1);
      pr.rms_mm = pr.correspondences ? std::sqrt(acc.pair_sse[i][j] / pr.correspondences) : 0.0;
      pr.markers = acc.pair_markers[i][j];
      pr.marker_rms_mm = pr.markers ? std::sqrt(acc.pair_marker_sse[i][j] / pr.markers) : 0.0;
      if (features[i].rows() > 0 && features[j].rows() > 0) {
        const FixtureAgreement a = CompareFixtures(features[i], features[j], o.height_cell_mm);
        pr.fixture_agree = a.agree, pr.fixture_disagree = a.disagree;
      }
      sum->pairs.push_back(pr);
    }
  auto shared = [](const PairResidual& p) { return std::max(p.overlap, p.reverse_overlap); };
  auto seen = [](const PairResidual& p) { return p.fixture_agree + p.fixture_disagree; };
  auto contradicted = [&](const PairResidual& p) {
    return p.fixture_disagree >= 2 && p.fixture_disagree > o.max_fixture_disagreement * seen(p);
  };
  auto searched = [&](const PairResidual& p) {  // cells agreeing in the search that placed the later scan
    return sum->coarse_method[p.j] == "fixture" || sum->coarse_method[p.j] == "bench" ? sum->coarse_matched[p.j] : 0;
  };
  auto fixed_by = [&](const PairResidual& p) -> std::string {
    if (p.markers >= 3) return "markers";
    auto in_one_frame = [&](int k) { return k == 0 || sum->coarse_method[k] == "aligned"; };
    if (in_one_frame(p.i) && in_one_frame(p.j)) return "one frame";
    if (std::max(p.fixture_agree, searched(p)) >= o.min_fixture_cells) return "fixture";
    if (std::min(sum->constraint[p.i], sum->constraint[p.j]) >= o.well_conditioned) return "surface";
    return "";
  };
  for (auto& p : sum->pairs) {
    const bool links = shared(p) >= o.min_overlap && !contradicted(p) && !fixed_by(p).empty();
    p.links = links;
    p.evidence = links ? fixed_by(p) : "";
    if (links) parent[root(p.i)] = root(p.j);
  }
  auto evidence = [&](const PairResidual& p) {
    return "scans " + std::to_string(p.i) + "-" + std::to_string(p.j) + ": " + Percent(shared(p)) +
                    " of the points on the other's surface (rms " + Fixed(p.rms_mm, 3) + " mm), fixture feature cells " +
                    std::to_string(p.fixture_agree) + " agree / " + std::to_string(p.fixture_disagree) +
                    " disagree at the final poses, " + std::to_string(searched(p)) + " agreeing in the rotation search (" +
                    std::to_string(o.min_fixture_cells) + " agreeing needed, at most " +
                    Percent(o.max_fixture_disagreement) + " disagreeing), pose Hessian ratios " +
                    Fixed(sum->constraint[p.i], 4) + " / " + Fixed(sum->constraint[p.j], 4) + " (" +
                    Fixed(o.well_conditioned, 3) + " lets the surface alone fix the pose), " +
                    std::to_string(p.markers) + " shared markers";
  };
  std::string lonely;
  for (int i = 1; i < n; ++i) {
    if (root(i) == root(0)) continue;
    const PairResidual* p = nullptr;  // the pair of scan i with the most shared surface
    for (const auto& q : sum->pairs)
      if ((q.i == i || q.j == i) && (!p || shared(q) > shared(*p))) p = &q;
    std::string why = "under " + Percent(o.min_overlap) + " of its points have a partner in any other scan";
    if (p && shared(*p) >= o.min_overlap) {
      const int other = p->i == i ? p->j : p->i;
      if (contradicted(*p))
        why = "it meets scan " + std::to_string(other) + " only on symmetric parts (bench, ring, mirror) under a " +
              "spurious rotation of the ring: its fixture features disagree";
      else if (fixed_by(*p).empty())
        why = "it meets scan " + std::to_string(other) + " only where the surfaces leave the rotation about the " +
              "axis free, and nothing fixes that rotation";
      else
        why = "it overlaps scan " + std::to_string(other) + ", but neither is linked to scan 0";
      why += " (" + evidence(*p) + "; coarse " + sum->coarse_method[i] + ", " + Fixed(sum->coarse_angle_deg[i], 1) +
             " deg, contrast " + Fixed(sum->coarse_contrast[i], 2) + ")";
    } else if (p) {
      why += " (best: " + Percent(shared(*p)) + " with scan " + std::to_string(p->i == i ? p->j : p->i) + ")";
    }
    lonely += (lonely.empty() ? "" : "; ") + std::string("scan ") + std::to_string(i) + " ('" + scans[i].name +
              "') does not overlap the other scans: " + why;
  }
  if (!lonely.empty())
    throw Error("registration: " + lonely +
                ". Partial scans of one mirror need about 30 % overlap between neighbours, including the clamp ring "
                "with its bolts (or shared markers)");
}

// Coarse pose of scan k from the markers it shares with the scans placed
// before it (their mean position in the first scan's frame, the placed scans
// at `marker_pose`: their own marker fit, not the ICP result, which may slide
// along a motion the surfaces leave free). False, with a warning, when there
// are markers but fewer than 3 usable shared ones.
bool MarkerGuess(const std::vector<PointCloud>& scans, int k, const std::vector<Eigen::Isometry3d>& marker_pose,
                 const RegistrationOptions& o, RegistrationSummary* sum, Eigen::Isometry3d* guess) {
  if (scans[k].markers.empty()) return false;
  std::map<std::string, std::pair<Eigen::Vector3d, int>> seen;
  for (int i = 0; i < k; ++i)
    for (const auto& m : scans[i].markers) {
      auto& [p, count] = seen.try_emplace(m.id, Eigen::Vector3d::Zero(), 0).first->second;
      p += marker_pose[i] * m.p, ++count;
    }
  std::vector<Marker> known;
  for (const auto& [id, pc] : seen) known.push_back({id, pc.first / pc.second});
  const MarkerAlignment ma = AlignMarkers(scans[k].markers, known);
  if (!ma.ok) {
    sum->warnings.push_back("scan " + std::to_string(k) + " ('" + scans[k].name + "') shares " +
                            std::to_string(ma.shared) +
                            " marker(s) with the scans before it (3 not in a line are needed); coarse alignment from "
                            "the fixture");
    return false;
  }
  if (ma.worst_mm > o.marker_tolerance_mm)
    throw Error("registration of scan " + std::to_string(k) + " ('" + scans[k].name + "'): marker '" + ma.worst_id +
                "' lies " + std::to_string(ma.worst_mm) + " mm from its place in the scans before it (" +
                std::to_string(ma.shared) + " shared markers, tolerance " + std::to_string(o.marker_tolerance_mm) +
                " mm); a marker moved between scans, or two markers share an id");
  *guess = ma.fixed_from_moving;
  return true;
}

// Each scan downsampled, with normals facing its bench's up and an index.
std::vector<std::unique_ptr<Prepared>> PrepareScans(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures,
                                                    const RegistrationOptions& o) {
  std::vector<std::unique_ptr<Prepared>> prep(scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    auto p = std::make_unique<Prepared>();
    const PointCloud ds = VoxelDownsample(scans[i], o.voxel_mm);
    p->P = ds.P;
    p->centroid = ds.P.colwise().mean().transpose();
    Eigen::Vector3d up = fixtures[i].has_bench ? fixtures[i].bench.normal : Eigen::Vector3d::UnitZ();
    p->N = EstimateNormals(ds, o.normal_neighbors, p->centroid + 1e4 * up, o.threads);
    p->index = std::make_unique<PointIndex>(p->P);
    prep[i] = std::move(p);
  }
  return prep;
}

// Scans exported in one frame (aligned by the scanner's software) already
// lie on each other where they overlap: then the coarse step is skipped
// (fine, joint and the quality checks still run).
bool ShareOneFrame(const std::vector<std::unique_ptr<Prepared>>& prep, const RegistrationOptions& o, RegistrationSummary* sum) {
  const int n = static_cast<int>(prep.size());
  std::vector<double> near(n, 0.0), close(n, 0.0);
  tbb::parallel_for(1, n, [&](int k) {
    long long within = 0, onto = 0;
    const Eigen::Index count = prep[k]->P.rows();
    for (Eigen::Index r = 0; r < count; ++r) {
      const Eigen::Vector3d p = prep[k]->P.row(r).transpose();
      double best = 1e300, normal_gap = 1e300;
      for (int i = 0; i < n; ++i) {
        if (i == k) continue;
        int nb = 0;
        double d2 = 0;
        if (!prep[i]->index->Nearest(p, &nb, &d2) || d2 >= best) continue;
        best = d2;
        normal_gap = std::abs(prep[i]->N.row(nb).dot(p.transpose() - prep[i]->P.row(nb)));
      }
      if (best < 4 * o.voxel_mm * o.voxel_mm) {
        ++within;
        if (normal_gap < o.voxel_mm / 3) ++onto;
      }
    }
    near[k] = static_cast<double>(within) / std::max<Eigen::Index>(count, 1);
    close[k] = static_cast<double>(onto) / std::max<Eigen::Index>(count, 1);
  });
  bool aligned = true;
  std::string shares;
  for (int k = 1; k < n; ++k) {
    aligned = aligned && close[k] >= std::max(o.min_overlap, 0.05) && close[k] >= 0.8 * near[k];
    shares += (k > 1 ? ", " : "") + Percent(close[k]) + " of " + Percent(near[k]);
  }
  if (aligned)
    sum->warnings.push_back("the scans already share one frame (points of each scan lying on another scan as "
                            "they are: " + shares + " of those near one): coarse alignment skipped");
  return aligned;
}

// Coarse pose of scan k from the rotation about the ring axis that matches
// its fixture features to those of the scans placed before it.
Eigen::Isometry3d FixtureGuess(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures, int k,
                               const RegistrationOptions& o, RegistrationSummary* sum) {
  const Fixture& f0 = fixtures[0];
  const Fixture& fk = fixtures[k];
  // Reference: placed scans in the first scan's fixture frame; moving: scan k
  // in its own fixture frame.
  std::vector<Points> placed;
  Eigen::Index total = 0;
  for (int i = 0; i < k; ++i) {
    placed.push_back(FixtureFeatures(scans[i], f0.fixture_from_scan * sum->first_from_scan[i], f0));
    total += placed.back().rows();
  }
  Points R(total, 3);
  total = 0;
  for (const auto& F : placed) R.middleRows(total, F.rows()) = F, total += F.rows();
  const Points M = FixtureFeatures(scans[k], fk.fixture_from_scan, fk);
  double contrast = 0;
  int matched = 0;
  double angle = 0;
  // The ring's pattern first (it needs both rims); the height images of
  // the whole fixture when it finds no distinct rotation.
  std::string pattern_refusal;
  bool found = false;
  if (f0.has_ring && fk.has_ring) {
    try {
      angle = SearchRingPattern(R, M, std::min(f0.ring_inner_radius_mm, fk.ring_inner_radius_mm), o.point_spacing_mm, o,
                                &contrast, &matched);
      found = contrast >= o.min_pattern_contrast;
    } catch (const Error& e) {
      pattern_refusal = std::string(e.what()) + "; on height images of the fixture: ";
    }
  }
  if (!found) {
    try {
      angle = SearchRingRotation(R, M, o, &contrast, &matched);
    } catch (const Error& e) {
      throw Error("registration: scan " + std::to_string(k) + " ('" + scans[k].name +
                  "') does not overlap the scans before it: " + pattern_refusal + e.what());
    }
  }
  sum->coarse_angle_deg[k] = angle * 180 / M_PI;
  sum->coarse_contrast[k] = contrast;
  sum->coarse_matched[k] = matched;
  sum->coarse_method[k] = f0.has_ring && fk.has_ring ? "fixture" : "bench";
  if (contrast < o.min_coarse_contrast)
    throw Error("registration of scan " + std::to_string(k) + " ('" + scans[k].name +
                "') is degenerate: the rotation about the ring axis is not determined (best and runner-up "
                "rotations score within a factor " + std::to_string(contrast) +
                "); include the clamp ring with its bolts (or markers) in the overlap, or pass --aligned "
                "if the scans already share a frame");
  return f0.fixture_from_scan.inverse() * RotZ(angle) * fk.fixture_from_scan;
}

// Point-to-plane ICP of scan k against everything placed so far: Gauss-Newton
// on the correspondences of the joint refinement (blocks of points in
// parallel, summed in a fixed order), at shrinking distances.
void IcpOntoPlaced(const std::vector<std::unique_ptr<Prepared>>& prep, const std::vector<PointCloud>& scans, int k,
                   const Eigen::Vector3d& origin, const RegistrationOptions& o, RegistrationSummary* sum) {
  for (double d : o.icp_distances_mm)
    for (int it = 0; it < o.icp_iterations; ++it) {
      Accumulator step;
      Accumulate(prep, scans, sum->first_from_scan, origin, d, d, o.marker_sigma_mm, &step, k);
      Eigen::Matrix<double, 6, 6> H = step.H.block<6, 6>(6 * k, 6 * k);
      if (step.count[k] < 6) break;
      H.diagonal().array() += 1e-9 * H.diagonal().maxCoeff();
      const Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-step.g.segment<6>(6 * k));
      sum->first_from_scan[k] = Increment(xi, origin) * sum->first_from_scan[k];
      // Converged: below 1 um of motion at a metre from the origin.
      if (xi.head<3>().norm() * 1000 + xi.tail<3>().norm() < 1e-3) break;
    }
}

// Joint refinement of all poses (scan 0 fixed); returns the accumulator at
// the final poses.
Accumulator RefineJointly(const std::vector<std::unique_ptr<Prepared>>& prep, const std::vector<PointCloud>& scans,
                          const Eigen::Vector3d& origin, const RegistrationOptions& o, RegistrationSummary* sum) {
  const int n = static_cast<int>(scans.size());
  Accumulator acc;
  const double max_nn = 1.5 * o.voxel_mm;
  for (int it = 0; it < o.joint_iterations; ++it) {
    Accumulate(prep, scans, sum->first_from_scan, origin, max_nn, o.joint_distance_mm, o.marker_sigma_mm, &acc);
    const int m = 6 * (n - 1);
    Eigen::MatrixXd H = acc.H.bottomRightCorner(m, m);
    const Eigen::VectorXd g = acc.g.tail(m);
    H.diagonal().array() += 1e-9 * H.diagonal().maxCoeff();
    const Eigen::VectorXd xi = H.ldlt().solve(-g);
    for (int k = 1; k < n; ++k)
      sum->first_from_scan[k] = Increment(xi.segment<6>(6 * (k - 1)), origin) * sum->first_from_scan[k];
    if (xi.cwiseAbs().maxCoeff() < 1e-9) break;
  }
  Accumulate(prep, scans, sum->first_from_scan, origin, max_nn, o.joint_distance_mm, o.marker_sigma_mm, &acc);
  return acc;
}

// Per scan: rms at the final poses and how well the surfaces constrain its
// pose (smallest over largest Hessian eigenvalue).
void MeasureFinalPoses(const std::vector<PointCloud>& scans, const Accumulator& acc, RegistrationSummary* sum) {
  const int n = static_cast<int>(scans.size());
  sum->rms_mm.resize(n);
  sum->constraint.resize(n);
  for (int i = 0; i < n; ++i) {
    sum->rms_mm[i] = acc.count[i] ? std::sqrt(acc.sse[i] / acc.count[i]) : 0.0;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(acc.own[i]);
    const double hi = eig.eigenvalues().maxCoeff();
    sum->constraint[i] = hi > 0 ? eig.eigenvalues().minCoeff() / hi : 0.0;
  }
}

// A scan whose pose the surfaces leave free is refused.
void RefuseUnconstrained(const std::vector<PointCloud>& scans, const RegistrationOptions& o, const RegistrationSummary& sum) {
  for (std::size_t i = 0; i < scans.size(); ++i)
    if (sum.constraint[i] < o.min_constraint)
      throw Error("registration of scan " + std::to_string(i) + " ('" + scans[i].name +
                  "') is degenerate: the alignment leaves a motion unconstrained (Hessian eigenvalue ratio " +
                  std::to_string(sum.constraint[i]) + " < " + std::to_string(o.min_constraint) +
                  "), as for a bare sphere or paraboloid, or scans that barely overlap; include the fixture (clamp ring, "
                  "bolts, bench) in the scans, with about 30 % overlap between neighbours");
}

RegistrationSummary RegisterOnArena(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures,
                                    const RegistrationOptions& o) {
  const int n = static_cast<int>(scans.size());
  if (n == 0) throw Error("registration: no scans given");
  if (static_cast<int>(fixtures.size()) != n) throw Error("registration: one fixture per scan is required");
  RegistrationSummary sum;
  sum.first_from_scan.assign(n, Eigen::Isometry3d::Identity());
  sum.coarse_angle_deg.assign(n, 0.0);
  sum.coarse_contrast.assign(n, 0.0);
  sum.coarse_matched.assign(n, 0);
  sum.coarse_method.assign(n, "reference");
  const std::vector<std::unique_ptr<Prepared>> prep = PrepareScans(scans, fixtures, o);
  const Eigen::Vector3d origin = prep[0]->centroid;
  if (n == 1) {
    sum.rms_mm.assign(1, 0.0);
    sum.constraint.assign(1, 1.0);
    return sum;
  }
  const bool aligned = o.assume_aligned || ShareOneFrame(prep, o, &sum);

  // Sequential: coarse + ICP of scan k against the scans placed before it.
  std::vector<Eigen::Isometry3d> marker_pose(n, Eigen::Isometry3d::Identity());
  for (int k = 1; k < n; ++k) {
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
    if (aligned) {
      sum.coarse_method[k] = "aligned";
    } else if (MarkerGuess(scans, k, marker_pose, o, &sum, &guess)) {
      sum.coarse_method[k] = "markers";
    } else if (fixtures[0].has_bench && fixtures[k].has_bench) {
      guess = FixtureGuess(scans, fixtures, k, o, &sum);
    } else {
      sum.coarse_method[k] = "none";
      sum.warnings.push_back("scan " + std::to_string(k) +
                             ": no bench/fixture found, so no coarse alignment; ICP starts from the scan's own pose");
    }
    sum.first_from_scan[k] = guess;
    IcpOntoPlaced(prep, scans, k, origin, o, &sum);
    marker_pose[k] = sum.coarse_method[k] == "markers" ? guess : sum.first_from_scan[k];
  }
  const Accumulator acc = RefineJointly(prep, scans, origin, o, &sum);
  MeasureFinalPoses(scans, acc, &sum);
  CheckOverlap(scans, fixtures, prep, acc, o, &sum);
  RefuseUnconstrained(scans, o, sum);
  return sum;
}

}  // namespace

RegistrationSummary RegisterScans(const std::vector<PointCloud>& scans, const std::vector<Fixture>& fixtures,
                                  const RegistrationOptions& o) {
  o.Check();
  tbb::task_arena arena(ResolveThreads(o.threads));
  return arena.execute([&] { return RegisterOnArena(scans, fixtures, o); });
}

}  // namespace anamorph::scan
