// Rotation search about the ring axis on height images (fixture frame), and
// the same comparison of two scans at their final poses.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_map>
#include <vector>

#include <tbb/parallel_for.h>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/register.h"

namespace anamorph::scan {

void RegistrationOptions::Check() const {
  auto fail = [](const std::string& f, double v, const std::string& rule) {
    throw Error("registration." + f + " = " + std::to_string(v) + ": " + rule);
  };
  if (!(voxel_mm > 0)) fail("voxel_mm", voxel_mm, "must be > 0");
  if (normal_neighbors < 5) fail("normal_neighbors", normal_neighbors, "must be >= 5");
  if (icp_distances_mm.empty()) throw Error("registration.icp_distances_mm: must list at least one distance");
  for (double d : icp_distances_mm)
    if (!(d > 0)) fail("icp_distances_mm", d, "every distance must be > 0");
  if (icp_iterations < 1) fail("icp_iterations", icp_iterations, "must be >= 1");
  if (joint_iterations < 0) fail("joint_iterations", joint_iterations, "must be >= 0");
  if (!(joint_distance_mm > 0)) fail("joint_distance_mm", joint_distance_mm, "must be > 0");
  if (!(min_overlap >= 0 && min_overlap < 1)) fail("min_overlap", min_overlap, "must be in [0, 1)");
  if (!(max_fixture_disagreement >= 0 && max_fixture_disagreement <= 1))
    fail("max_fixture_disagreement", max_fixture_disagreement, "must be in [0, 1]");
  if (!(min_constraint >= 0)) fail("min_constraint", min_constraint, "must be >= 0");
  if (min_fixture_cells < 1) fail("min_fixture_cells", min_fixture_cells, "must be >= 1");
  if (!(well_conditioned > min_constraint && well_conditioned <= 1))
    fail("well_conditioned", well_conditioned, "must be in (min_constraint, 1]");
  if (!(coarse_step_deg > 0 && coarse_step_deg <= 10)) fail("coarse_step_deg", coarse_step_deg, "must be in (0, 10]");
  if (!(height_cell_mm > 0)) fail("height_cell_mm", height_cell_mm, "must be > 0");
  if (!(point_spacing_mm > 0)) fail("point_spacing_mm", point_spacing_mm, "must be > 0");
  if (!(min_coarse_contrast >= 1)) fail("min_coarse_contrast", min_coarse_contrast, "must be >= 1");
  if (!(min_pattern_contrast >= 1)) fail("min_pattern_contrast", min_pattern_contrast, "must be >= 1");
  if (!(marker_sigma_mm > 0)) fail("marker_sigma_mm", marker_sigma_mm, "must be > 0");
  if (!(marker_tolerance_mm > 0)) fail("marker_tolerance_mm", marker_tolerance_mm, "must be > 0");
  if (threads < 0) fail("threads", threads, "must be >= 0 (0: all cores)");
}

namespace {

// Height image of fixture points (fixture frame): mean z of flat cells (>= 3
// points, spread < 0.5 mm). Walls, edges and isolated outliers are left out:
// they are symmetric or random and would bias the count towards the largest
// overlap.
class HeightImage {
 public:
  HeightImage(const Points& P, double cell) : cell_(cell) {
    struct Cell {
      double sum = 0, sum2 = 0;
      int n = 0;
    };
    std::unordered_map<long long, Cell> image;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      Cell& c = image[Key(P(i, 0), P(i, 1))];
      c.sum += P(i, 2);
      c.sum2 += P(i, 2) * P(i, 2);
      ++c.n;
    }
    for (const auto& [k, c] : image) {
      if (c.n < 3) continue;
      const double m = c.sum / c.n;
      if (c.sum2 / c.n - m * m < 0.25) flat_[k] = m;
    }
  }

  // Cell centres and heights of the flat cells that stand out of the
  // rotationally symmetric profile: a cell whose height differs by more than
  // 2 mm from the median height of the flat cells at its radius (and at the
  // neighbouring radii, so the edges of the ring and flange are not taken).
  // Bolt heads, blocks and objects on the bench are features; the bench, the
  // flange and every level of the ring top are not, however many there are.
  Points Features() const {
    std::unordered_map<long long, std::vector<double>> by_radius;
    for (const auto& [k, z] : flat_) by_radius[RadiusBin(k)].push_back(z);
    std::unordered_map<long long, double> profile;
    for (auto& [b, zs] : by_radius) {
      std::nth_element(zs.begin(), zs.begin() + zs.size() / 2, zs.end());
      profile[b] = zs[zs.size() / 2];
    }
    auto stands_out = [&](long long bin, double z) {
      const auto it = profile.find(bin);
      return it == profile.end() || std::abs(z - it->second) > 2;
    };
    Points f(static_cast<Eigen::Index>(flat_.size()), 3);
    Eigen::Index r = 0;
    for (const auto& [k, z] : flat_) {
      const long long b = RadiusBin(k);
      if (!stands_out(b, z) || !stands_out(b - 1, z) || !stands_out(b + 1, z)) continue;
      const Eigen::Vector2d c = Centre(k);
      f.row(r++) << c.x(), c.y(), z;
    }
    f.conservativeResize(r, 3);
    return f;
  }

  // Features rotated by `angle` about Z that land on an observed flat cell:
  // heights agreeing within 1.5 mm (+1) or not (-1); unobserved cells count 0,
  // so the size of the overlap adds no bias.
  FixtureAgreement Compare(const Points& features, double angle) const {
    const double c = std::cos(angle), s = std::sin(angle);
    FixtureAgreement a;
    for (Eigen::Index i = 0; i < features.rows(); ++i) {
      const double x = c * features(i, 0) - s * features(i, 1), y = s * features(i, 0) + c * features(i, 1);
      const auto it = flat_.find(Key(x, y));
      if (it == flat_.end()) continue;
      if (std::abs(features(i, 2) - it->second) < 1.5) ++a.agree;
      else ++a.disagree;
    }
    return a;
  }

 private:
  Eigen::Vector2d Centre(long long k) const {
    const long long ix = (k >> 21) - (1LL << 20), iy = (k & ((1LL << 21) - 1)) - (1LL << 20);
    return {(ix + 0.5) * cell_, (iy + 0.5) * cell_};
  }
  long long RadiusBin(long long k) const { return static_cast<long long>(std::floor(Centre(k).norm() / cell_)); }
  long long Key(double x, double y) const {
    const long long ix = static_cast<long long>(std::floor(x / cell_)) + (1LL << 20);
    const long long iy = static_cast<long long>(std::floor(y / cell_)) + (1LL << 20);
    return (ix << 21) | iy;
  }
  double cell_;
  std::unordered_map<long long, double> flat_;
};

}  // namespace

FixtureAgreement CompareFixtures(const Points& a, const Points& b, double cell_mm) {
  const HeightImage ia(a, cell_mm), ib(b, cell_mm);
  FixtureAgreement x = ib.Compare(ia.Features(), 0), y = ia.Compare(ib.Features(), 0);
  return {x.agree + y.agree, x.disagree + y.disagree};
}

double SearchRingRotation(const Points& reference, const Points& moving, const RegistrationOptions& o,
                          double* contrast, int* matched) {
  const HeightImage ref_image(reference, o.height_cell_mm), mov_image(moving, o.height_cell_mm);
  const Points ref_features = ref_image.Features(), mov_features = mov_image.Features();
  // Both directions: features of each scan tested against the other's image.
  auto agreement = [&](double angle) {
    const FixtureAgreement a = ref_image.Compare(mov_features, angle), b = mov_image.Compare(ref_features, -angle);
    return FixtureAgreement{a.agree + b.agree, a.disagree + b.disagree};
  };
  auto score = [&](double angle) {
    const FixtureAgreement a = agreement(angle);
    return -static_cast<double>(a.agree - a.disagree);
  };
  const int min_matched = 10;
  const double step = o.coarse_step_deg * M_PI / 180;
  const int steps = static_cast<int>(std::round(2 * M_PI / step));
  std::vector<double> scores(steps);
  tbb::parallel_for(0, steps, [&](int k) { scores[k] = score(-M_PI + k * step); });
  int best = 0;
  for (int k = 0; k < steps; ++k)
    if (scores[k] < scores[best]) best = k;
  const FixtureAgreement at_best = agreement(-M_PI + best * step);
  if (at_best.disagree > at_best.agree / 2)
    throw Error("coarse registration: no rotation makes the fixtures agree (at the best one, " +
                std::to_string(at_best.disagree) + " feature cells disagree and " + std::to_string(at_best.agree) +
                " agree); the scans do not overlap, or the fixture moved between scans");
  if (at_best.agree < min_matched)
    throw Error("coarse registration: the scans share no region of the fixture (fewer than " +
                std::to_string(min_matched) +
                " fixture points in common at any rotation); the scans do not overlap: scan with more overlap "
                "(about 30 %) between neighbours");
  // Runner-up: the best score at least 10 degrees away.
  double runner = 0;
  for (int k = 0; k < steps; ++k) {
    const double d = std::abs(std::remainder((k - best) * step, 2 * M_PI));
    if (d > 10 * M_PI / 180) runner = std::min(runner, scores[k]);
  }
  // Refine at step / 10.
  double best_angle = -M_PI + best * step, best_score = scores[best];
  for (int k = -10; k <= 10; ++k) {
    const double a = -M_PI + best * step + k * step / 10;
    const double sc = score(a);
    if (sc < best_score) best_score = sc, best_angle = a;
  }
  if (matched) *matched = agreement(best_angle).agree;
  if (contrast) *contrast = runner < 0 ? best_score / runner : 1e9;
  if (best_score >= 0 && contrast) *contrast = 0;
  return best_angle;
}

}  // namespace anamorph::scan
