// Marker geometry that does not move with the tone curve or the blur. Where a
// white bit lies inside the marker's black border, a profile across the
// border is a dark bar between two white prints: the optics blur it
// symmetrically, and any monotone tone curve keeps that symmetry, so the
// bar's centre is the border's midline whatever the curve (an edge, by
// contrast, moves with it: ArUco's corners sat a quarter pixel inside the
// blurred sRGB markers of issue 20, and outside linear ones). The four
// midlines, fitted as lines and intersected, give the corners of the midline
// square. Cells only a few pixels deep (markers under about 28 px, or seen
// at a grazing angle) leave a bias of a few hundredths of a pixel.
#include "anamorph/scan/marker_corners.h"

#include <opencv2/aruco.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"

namespace anamorph::scan {
namespace {

cv::aruco::PREDEFINED_DICTIONARY_NAME DictionaryId(const std::string& name) {
  if (name == "4X4_50") return cv::aruco::DICT_4X4_50;
  if (name == "5X5_100") return cv::aruco::DICT_5X5_100;
  if (name == "6X6_250") return cv::aruco::DICT_6X6_250;
  throw Error("photos.dictionary = '" + name + "': must be 4X4_50, 5X5_100 or 6X6_250");
}

constexpr double kStep = 0.125;  // profile sample spacing, px
constexpr int kIterations = 3;
constexpr double kMinContrast = 25;  // image levels between the white prints and the black border

struct Line {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();   // start (a corner of the midline square)
  Eigen::Vector2d t = Eigen::Vector2d::UnitX();  // unit direction
  Eigen::Vector2d n = Eigen::Vector2d::UnitY();  // unit normal, outward
  double length = 0;
};

double Bilinear(const cv::Mat& g, const Eigen::Vector2d& q, bool* inside) {
  const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
  if (x < 0 || y < 0 || x + 1 >= g.cols || y + 1 >= g.rows) {
    *inside = false;
    return 0;
  }
  const double fx = q.x() - x, fy = q.y() - y;
  return (1 - fx) * (1 - fy) * g.at<std::uint8_t>(y, x) + fx * (1 - fy) * g.at<std::uint8_t>(y, x + 1) +
         (1 - fx) * fy * g.at<std::uint8_t>(y + 1, x) + fx * fy * g.at<std::uint8_t>(y + 1, x + 1);
}

// Centre of the dark bar in the profile across `l` at `s` (the bar a cell
// deep about its middle): offset along n, or NaN. The centre is where the
// profile is most nearly its own mirror image over the bar and the dark
// half of its two edges, so neither white's level counts (the white bit inside reads
// darker than the margin outside when its neighbours are black, and either
// one weighted by its level pulls the centre).
double BarCentre(const cv::Mat& g, const Line& l, double s, double cell) {
  const double reach = cell + 2.5;
  const int m = static_cast<int>(std::floor(reach / kStep));
  std::vector<double> v;
  bool inside = true;
  for (int i = -m; i <= m; ++i) v.push_back(Bilinear(g, l.p + s * l.t + i * kStep * l.n, &inside));
  if (!inside) return NAN;
  const auto at = [&](double t) {  // linear between the samples
    const double x = t / kStep + m;
    const int i = std::clamp(static_cast<int>(std::floor(x)), 0, 2 * m - 1);
    return v[i] + (x - i) * (v[i + 1] - v[i]);
  };
  double dark = 1e300, inner = 0, outer = 0;
  for (int i = -m; i <= m; ++i) {
    const double t = i * kStep;
    if (std::abs(t) < 0.5 * cell) dark = std::min(dark, v[i + m]);
    else if (t < 0) inner = std::max(inner, v[i + m]);
    else outer = std::max(outer, v[i + m]);
  }
  if (std::min(inner, outer) - dark < kMinContrast) return NAN;
  const double half = 0.5 * cell + 0.4, limit = 0.4 * cell, h = 0.05;
  const auto cost = [&](double c) {
    double e = 0;
    for (double t = kStep; t <= half; t += kStep) {
      const double d = at(c + t) - at(c - t);
      e += d * d;
    }
    return e;
  };
  double best = 0, best_cost = 1e300;
  for (double c = -limit; c <= limit; c += h) {
    const double e = cost(c);
    if (e < best_cost) best_cost = e, best = c;
  }
  // A parabola through the best and its neighbours.
  const double em = cost(best - h), ep = cost(best + h), curv = em - 2 * best_cost + ep;
  if (curv > 0) best += std::clamp(0.5 * h * (em - ep) / curv, -h, h);
  return best;
}

// Least-squares line d = a + b s through the bar centres, stray ones dropped;
// only the offset when the centres span too little of the side to tilt it.
bool FitLine(const std::vector<double>& s, const std::vector<double>& d, double length, Line* l) {
  if (s.size() < 3) return false;
  const bool tilt = *std::max_element(s.begin(), s.end()) - *std::min_element(s.begin(), s.end()) > 0.3 * length;
  std::vector<bool> keep(s.size(), true);
  double a = 0, b = 0;
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, ss = 0, sd = 0, ssd = 0, sss = 0;
    for (std::size_t k = 0; k < s.size(); ++k)
      if (keep[k]) n += 1, ss += s[k], sd += d[k], ssd += s[k] * d[k], sss += s[k] * s[k];
    if (n < 3) return false;
    const double det = n * sss - ss * ss;
    b = tilt && det > 0 ? (n * ssd - ss * sd) / det : 0;
    a = (sd - b * ss) / n;
    std::vector<double> r;
    for (std::size_t k = 0; k < s.size(); ++k) r.push_back(std::abs(d[k] - a - b * s[k]));
    const double limit = 3 * 1.4826 * Median(r) + 0.05;
    for (std::size_t k = 0; k < s.size(); ++k) keep[k] = r[k] <= limit;
  }
  l->p += a * l->n;
  const Eigen::Vector2d t = (l->t + b * l->n).normalized();
  const Eigen::Vector2d n(-t.y(), t.x());
  l->n = n.dot(l->n) > 0 ? n : -n;
  l->t = t;
  return true;
}

bool Intersect(const Line& a, const Line& b, Eigen::Vector2d* x) {
  Eigen::Matrix2d A;
  A << a.t, -b.t;
  if (!(std::abs(A.determinant()) > 1e-6)) return false;
  const Eigen::Vector2d k = A.inverse() * (b.p - a.p);
  *x = a.p + k[0] * a.t;
  return true;
}

// Whether the inner cell j (0 .. bits - 1) along edge e of the marker is white;
// edge e runs from corner e to corner e + 1 in ArUco's order.
bool WhiteAlong(const cv::Mat& bits, int e, int j) {
  const int n = bits.rows;
  switch (e) {
    case 0: return bits.at<std::uint8_t>(0, j) != 0;
    case 1: return bits.at<std::uint8_t>(j, n - 1) != 0;
    case 2: return bits.at<std::uint8_t>(n - 1, n - 1 - j) != 0;
    default: return bits.at<std::uint8_t>(n - 1 - j, 0) != 0;
  }
}

}  // namespace

int MarkerCells(const std::string& dictionary) {
  switch (DictionaryId(dictionary)) {
    case cv::aruco::DICT_4X4_50: return 6;
    case cv::aruco::DICT_5X5_100: return 7;
    default: return 8;
  }
}

double Squareness(const MarkerSighting& m) {
  double lo = 1e300, hi = 0;
  for (int c = 0; c < 4; ++c) {
    const double l = (m.corners[(c + 1) % 4] - m.corners[c]).norm();
    lo = std::min(lo, l), hi = std::max(hi, l);
  }
  return hi > 0 ? lo / hi : 0;
}

bool MarkerMeasurable(const std::string& dictionary, int id) {
  const auto dict = cv::aruco::getPredefinedDictionary(DictionaryId(dictionary));
  if (id < 0 || id >= dict->bytesList.rows) return false;
  const int inner = MarkerCells(dictionary) - 2;
  const cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.rowRange(id, id + 1), inner);
  for (int e = 0; e < 4; ++e) {
    bool white = false;
    for (int j = 0; j < inner; ++j) white = white || WhiteAlong(bits, e, j);
    if (!white) return false;
  }
  return true;
}

MarkerImage FindMarkers(const cv::Mat& grey, const std::string& dictionary) {
  const auto dict = cv::aruco::getPredefinedDictionary(DictionaryId(dictionary));
  const int cells = MarkerCells(dictionary), inner = cells - 2;
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  std::vector<std::vector<cv::Point2f>> found;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, dict, found, ids, params);
  MarkerImage out;
  out.side_fraction = (cells - 1.0) / cells;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (std::count(ids.begin(), ids.end(), ids[k]) > 1) {  // the same marker twice: ambiguous
      ++out.rejected;
      continue;
    }
    const cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.rowRange(ids[k], ids[k] + 1), inner);
    // Start: the midline square inside ArUco's corners.
    std::array<Eigen::Vector2d, 4> c;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int j = 0; j < 4; ++j) c[j] = Eigen::Vector2d(found[k][j].x, found[k][j].y), centre += c[j] / 4;
    for (auto& q : c) q += (centre - q) / cells;
    bool ok = true;
    for (int it = 0; it < kIterations && ok; ++it) {
      std::array<Line, 4> lines;
      for (int e = 0; e < 4 && ok; ++e) {
        Line& l = lines[e];
        const Eigen::Vector2d a = c[e], b = c[(e + 1) % 4];
        l.p = a;
        l.length = (b - a).norm();
        l.t = (b - a) / l.length;
        l.n = Eigen::Vector2d(-l.t.y(), l.t.x());
        if (l.n.dot(a - centre) < 0) l.n = -l.n;
        // The midline square's side spans cells - 1 cells: inner cell j sits
        // from 0.5 + j to 1.5 + j of them. Profiles over the middle half of
        // each white one, a cell to either side of the midline; across the
        // side a cell is measured on the neighbouring sides (a marker seen
        // obliquely has cells half as deep as they are wide).
        const double cell = l.length / (cells - 1);
        const double across = (std::abs((c[(e + 3) % 4] - a).dot(l.n)) + std::abs((c[(e + 2) % 4] - b).dot(l.n))) /
                              (2 * (cells - 1));
        std::vector<double> s, d;
        for (int j = 0; j < inner; ++j) {
          if (!WhiteAlong(bits, e, j)) continue;
          for (double x = (0.75 + j) * cell; x <= (1.25 + j) * cell; x += std::min(0.5, 0.25 * cell)) {
            const double offset = BarCentre(grey, l, x, across);
            if (std::isfinite(offset) && std::abs(offset) < 0.4 * across) s.push_back(x), d.push_back(offset);
          }
        }
        ok = FitLine(s, d, l.length, &l);
      }
      for (int j = 0; j < 4 && ok; ++j) ok = Intersect(lines[(j + 3) % 4], lines[j], &c[j]);
      if (ok) centre = (c[0] + c[1] + c[2] + c[3]) / 4;
    }
    if (!ok) {
      ++out.rejected;
      continue;
    }
    MarkerSighting m;
    m.id = ids[k];
    // OpenCV puts the top-left pixel's centre at (0, 0), COLMAP at (0.5, 0.5).
    for (int j = 0; j < 4; ++j) m.corners[j] = c[j] + Eigen::Vector2d(0.5, 0.5);
    out.markers.push_back(m);
  }
  return out;
}

}  // namespace anamorph::scan
