// Rotation about the ring axis from the pattern of what stands out around
// the mirror (bolts and blocks on the clamp ring, objects on the bench), on a
// polar grid, where a rotation is an exact shift of the angular index.
#include <algorithm>
#include <cmath>
#include <vector>

#include <tbb/parallel_for.h>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/register.h"

namespace anamorph::scan {
namespace {

constexpr double kStandOutMm = 2.0;  // above the level typical of its radius: a bolt head, a block

// Cells of one scan on a polar grid about the fixture axis: which hold points
// (seen) and which stand out of the scan's rotationally symmetric pattern
// (feature). A cell is a feature when the share of its points standing
// kStandOutMm above their radius's median height exceeds its radius's typical
// share by a quarter: the bench, the ring top and the symmetric walls of a
// step or flange are then no features, however much of them a scan sees.
class PolarPattern {
 public:
  PolarPattern(const Points& P, double r0, double band_mm, int sectors, double angle_offset)
      : r0_(r0), band_(band_mm), sectors_(sectors) {
    std::vector<int> band_of(P.rows()), sector_of(P.rows());
    std::vector<std::vector<double>> heights;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const double u = (std::hypot(P(i, 0), P(i, 1)) - r0_) / band_;
      // Beyond 10 m of the opening nothing belongs to the fixture.
      const int b = u >= 0 && u < 10000 / band_ ? static_cast<int>(u) : -1;
      band_of[i] = b;
      if (b < 0) continue;
      if (b >= static_cast<int>(heights.size())) heights.resize(b + 1);
      heights[b].push_back(P(i, 2));
      const double a = std::atan2(P(i, 1), P(i, 0)) + angle_offset;
      sector_of[i] = Sector(a);
    }
    bands_ = static_cast<int>(heights.size());
    std::vector<double> level(bands_, 0.0);
    // A band is flat when at least half its points lie within 1 mm of one
    // level (the bench, the ring top with its bolts, a flange); a band across
    // a wall holds points at every height, in shares that change with the view.
    std::vector<char> flat(bands_, 0);
    for (int b = 0; b < bands_; ++b) {
      if (heights[b].empty()) continue;
      level[b] = Median(heights[b]);
      std::vector<double> dev;
      for (double z : heights[b]) dev.push_back(std::abs(z - level[b]));
      flat[b] = Median(dev) < 0.5 * kStandOutMm;
    }
    std::vector<int> total(bands_ * sectors_, 0), high(bands_ * sectors_, 0);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const int b = band_of[i];
      if (b < 0) continue;
      const int c = b * sectors_ + sector_of[i];
      ++total[c];
      if (P(i, 2) - level[b] > kStandOutMm) ++high[c];
    }
    seen_.assign(bands_ * sectors_, 0);
    feature_.assign(bands_ * sectors_, 0);
    for (int b = 0; b < bands_; ++b) {
      std::vector<double> shares;
      for (int t = 0; t < sectors_; ++t) {
        const int c = b * sectors_ + t;
        if (total[c] >= 2) shares.push_back(static_cast<double>(high[c]) / total[c]);
      }
      if (shares.empty() || !flat[b]) continue;
      const double typical = Median(shares);
      for (int t = 0; t < sectors_; ++t) {
        const int c = b * sectors_ + t;
        if (total[c] < 2) continue;
        seen_[c] = 1;
        if (high[c] >= 2 && static_cast<double>(high[c]) / total[c] > typical + 0.25) {
          feature_[c] = 1;
          features_.push_back(c);
        }
      }
    }
  }

  int Sector(double angle) const {
    const double u = (angle + M_PI) / (2 * M_PI);
    int t = static_cast<int>(std::floor((u - std::floor(u)) * sectors_));
    return std::clamp(t, 0, sectors_ - 1);
  }

  // Features of `moving` shifted by `shift` sectors that land on a seen cell
  // of this pattern, agreeing (feature there too) or not, and the same the
  // other way round.
  FixtureAgreement Compare(const PolarPattern& moving, int shift) const {
    FixtureAgreement a;
    auto count = [&](const PolarPattern& from, const PolarPattern& onto, int s) {
      for (int c : from.features_) {
        const int b = c / sectors_, t = c % sectors_;
        if (b >= onto.bands_) continue;
        const int d = b * sectors_ + ((t + s) % sectors_ + sectors_) % sectors_;
        if (!onto.seen_[d]) continue;
        if (onto.feature_[d]) ++a.agree;
        else ++a.disagree;
      }
    };
    count(moving, *this, shift);
    count(*this, moving, -shift);
    return a;
  }

  int sectors() const { return sectors_; }

 private:
  double r0_, band_;
  int sectors_, bands_ = 0;
  std::vector<char> seen_, feature_;
  std::vector<int> features_;
};

double Score(const FixtureAgreement& a) { return static_cast<double>(a.agree - a.disagree); }

}  // namespace

double SearchRingPattern(const Points& reference, const Points& moving, double inner_radius_mm, double spacing_mm,
                         const RegistrationOptions& o, double* contrast, int* matched) {
  // Cells that hold about ten points at the scans' spacing near the ring:
  // radial bands of 4 spacings (at least 2 mm), sectors 2.5 spacings wide at
  // the ring's opening (0.25-3 deg).
  const double band = std::max(2.0, 4 * spacing_mm);
  const double r_ring = std::max(inner_radius_mm, 50.0);
  const double sector_deg = std::clamp(2.5 * spacing_mm / r_ring * 180 / M_PI, 0.25, 3.0);
  const int sectors = static_cast<int>(std::round(360.0 / sector_deg));
  const double step = 2 * M_PI / sectors;
  const PolarPattern ref(reference, inner_radius_mm, band, sectors, 0.0);
  const PolarPattern mov(moving, inner_radius_mm, band, sectors, 0.0);
  std::vector<double> scores(sectors);
  tbb::parallel_for(0, sectors, [&](int s) { scores[s] = Score(ref.Compare(mov, s)); });
  const int best = static_cast<int>(std::max_element(scores.begin(), scores.end()) - scores.begin());
  const FixtureAgreement at_best = ref.Compare(mov, best);
  const int min_matched = o.min_fixture_cells;
  if (at_best.agree < min_matched)
    throw Error("coarse registration: the scans share no region of the clamp ring's pattern that fixes the rotation "
                "(at the best rotation " +
                std::to_string(at_best.agree) + " cells of bolts, blocks or objects agree, " +
                std::to_string(min_matched) + " needed); the scans do not overlap enough: scan with more overlap "
                "(about 30 %) between neighbours, each seeing bolts of the ring that the other sees");
  // True overlaps disagree at the edges of features (5-23 % of the cells on
  // the scenes tried).
  if (at_best.disagree > at_best.agree / 3)
    throw Error("coarse registration: no rotation makes the clamp ring's patterns agree (at the best one, " +
                std::to_string(at_best.disagree) + " cells of bolts, blocks or objects disagree and " +
                std::to_string(at_best.agree) + " agree); the scans do not overlap, or the fixture moved between scans");
  // Runner-up: the best score at least 10 degrees away.
  double runner = 0;
  for (int s = 0; s < sectors; ++s) {
    const double d = std::abs(std::remainder((s - best) * step, 2 * M_PI));
    if (d > 10 * M_PI / 180) runner = std::max(runner, scores[s]);
  }
  // Sub-sector refinement: the moving pattern rebuilt at fifths of a sector.
  double best_angle = best * step, best_score = scores[best];
  int best_agree = at_best.agree;
  for (int k = -2; k <= 2; ++k) {
    if (k == 0) continue;
    const PolarPattern shifted(moving, inner_radius_mm, band, sectors, k * step / 5);
    const FixtureAgreement a = ref.Compare(shifted, best);
    if (Score(a) > best_score) best_score = Score(a), best_angle = best * step + k * step / 5, best_agree = a.agree;
  }
  if (matched) *matched = best_agree;
  if (contrast) *contrast = runner > 0 ? best_score / runner : 1e9;
  return std::remainder(best_angle, 2 * M_PI);
}

}  // namespace anamorph::scan
