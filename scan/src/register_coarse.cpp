// Rotation search about the ring axis on height images (fixture frame).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_map>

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
  if (!(min_constraint >= 0)) fail("min_constraint", min_constraint, "must be >= 0");
  if (!(coarse_step_deg > 0 && coarse_step_deg <= 10)) fail("coarse_step_deg", coarse_step_deg, "must be in (0, 10]");
  if (!(height_cell_mm > 0)) fail("height_cell_mm", height_cell_mm, "must be > 0");
  if (!(min_coarse_contrast >= 1)) fail("min_coarse_contrast", min_coarse_contrast, "must be >= 1");
}

double SearchRingRotation(const Points& reference, const Points& moving, double plain_height,
                          const RegistrationOptions& o, double* contrast, int* matched) {
  const double cell = o.height_cell_mm;
  auto key = [&](double x, double y) {
    const long long ix = static_cast<long long>(std::floor(x / cell)) + (1LL << 20);
    const long long iy = static_cast<long long>(std::floor(y / cell)) + (1LL << 20);
    return (ix << 21) | iy;
  };
  // Height images: mean z of flat cells (>= 3 points, spread < 0.5 mm).
  // Walls, edges and isolated outliers are left out: they are symmetric or
  // random and would bias the count towards the largest overlap.
  struct Cell {
    double sum = 0, sum2 = 0;
    int n = 0;
  };
  auto build = [&](const Points& P) {
    std::unordered_map<long long, Cell> image;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      Cell& c = image[key(P(i, 0), P(i, 1))];
      c.sum += P(i, 2);
      c.sum2 += P(i, 2) * P(i, 2);
      ++c.n;
    }
    std::unordered_map<long long, double> flat;
    for (const auto& [k, c] : image) {
      if (c.n < 3) continue;
      const double m = c.sum / c.n;
      if (c.sum2 / c.n - m * m < 0.25) flat[k] = m;
    }
    return flat;
  };
  // Both directions: features of each scan tested against the other's image.
  auto features = [&](const std::unordered_map<long long, double>& cells) {
    Points f(static_cast<Eigen::Index>(cells.size()), 3);
    Eigen::Index r = 0;
    for (const auto& [k, z] : cells) {
      if (std::abs(z - plain_height) < 2) continue;
      const long long ix = (k >> 21) - (1LL << 20), iy = (k & ((1LL << 21) - 1)) - (1LL << 20);
      f.row(r++) << (ix + 0.5) * cell, (iy + 0.5) * cell, z;
    }
    f.conservativeResize(r, 3);
    return f;
  };
  const auto ref_image = build(reference), mov_image = build(moving);
  const Points ref_features = features(ref_image), mov_features = features(mov_image);
  // Score: feature cells that land on an observed flat cell of the other scan
  // count +1 when the heights agree (within 1.5 mm) and -1 when they do not
  // (a bolt landing on the plain ring top is evidence against the rotation);
  // cells the other scan did not see count 0, so the overlap size adds no bias.
  const int min_matched = 10;
  int bad_total = 0;
  auto one_way = [&](const Points& f, const std::unordered_map<long long, double>& image, double angle, int* good_out) {
    const double c = std::cos(angle), s = std::sin(angle);
    int good = 0, bad = 0;
    for (Eigen::Index i = 0; i < f.rows(); ++i) {
      const double x = c * f(i, 0) - s * f(i, 1), y = s * f(i, 0) + c * f(i, 1);
      const auto it = image.find(key(x, y));
      if (it == image.end()) continue;
      if (std::abs(f(i, 2) - it->second) < 1.5) ++good;
      else ++bad;
    }
    if (good_out) *good_out += good, bad_total += bad;
    return good - bad;
  };
  auto score = [&](double angle, int* count) {
    if (count) *count = 0;
    const int v = one_way(mov_features, ref_image, angle, count) + one_way(ref_features, mov_image, -angle, count);
    return -static_cast<double>(v);
  };
  const double step = o.coarse_step_deg * M_PI / 180;
  const int steps = static_cast<int>(std::round(2 * M_PI / step));
  std::vector<double> scores(steps);
  int best = 0;
  for (int k = 0; k < steps; ++k) {
    scores[k] = score(-M_PI + k * step, nullptr);
    if (scores[k] < scores[best]) best = k;
  }
  int best_good = 0;
  bad_total = 0;
  score(-M_PI + best * step, &best_good);
  if (bad_total > best_good / 2)
    throw Error("coarse registration: no rotation makes the fixtures agree (at the best one, " +
                std::to_string(bad_total) + " feature cells disagree and " + std::to_string(best_good) +
                " agree); the scans do not overlap, or the fixture moved between scans");
  if (best_good < min_matched)
    throw Error("coarse registration: the scans share no region of the fixture (fewer than " +
                std::to_string(min_matched) +
                " fixture points in common at any rotation); scan with more overlap (about 30 %) between neighbours");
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
    const double sc = score(a, nullptr);
    if (sc < best_score) best_score = sc, best_angle = a;
  }
  int n = 0;
  score(best_angle, &n);
  if (matched) *matched = n;
  if (contrast) *contrast = runner < 0 ? best_score / runner : 1e9;
  if (best_score >= 0 && contrast) *contrast = 0;
  return best_angle;
}

}  // namespace anamorph::scan
