#include "anamorph/deflect/decode.h"

#include "phase.h"

#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <optional>

#include "anamorph/deflect/height_field.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"

namespace anamorph::deflect {
namespace {

struct Measurement {
  Eigen::Vector3d normal;
  double confidence = 0;
};

// The normal at surface point Q from the decoded screen map, or nullopt where
// Q's pixel (and its neighbours) did not decode.
class NormalSampler {
 public:
  NormalSampler(const Rig& rig, const ScreenMap& map) : rig_(rig), map_(map) {}

  std::optional<Measurement> At(const Eigen::Vector3d& q) const {
    const auto pixel = rig_.camera.Project(q);
    if (!pixel) return std::nullopt;
    const double u = pixel->x(), v = pixel->y();
    const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
    if (i < 0 || j < 0 || i + 1 >= map_.x_px.cols || j + 1 >= map_.x_px.rows) return std::nullopt;
    const double fu = u - i, fv = v - j;
    double sx = 0, sy = 0, conf = 1;
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const double x = map_.x_px.at<double>(j + b, i + a), y = map_.y_px.at<double>(j + b, i + a);
        if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
        const double w = (a ? fu : 1 - fu) * (b ? fv : 1 - fv);
        sx += w * x, sy += w * y;
        conf = std::min(conf, static_cast<double>(map_.confidence.at<float>(j + b, i + a)));
        lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      }
    // Neighbours a fringe period apart straddle an unwrapping error or an edge.
    if (hi_x - lo_x > 0.25 * rig_.fringes.periods_px.back() || hi_y - lo_y > 0.25 * rig_.fringes.periods_px.back()) return std::nullopt;
    const Eigen::Vector3d s = rig_.screen.World(Eigen::Vector2d(sx, sy) * rig_.screen.pitch_mm);
    const Eigen::Vector3d n = ((rig_.camera.Center() - q).normalized() + (s - q).normalized()).normalized();
    return Measurement{n, conf};
  }

 private:
  const Rig& rig_;
  const ScreenMap& map_;
};

double Slope(const Eigen::Vector3d& n, int axis) { return -n[axis] / n.z(); }

double Bilinear(const GridMap& g, double x, double y) {
  const double fx = (x - g.x0) / g.spacing, fy = (y - g.y0) / g.spacing;
  const int i = std::clamp(static_cast<int>(std::floor(fx)), 0, g.nx - 2), j = std::clamp(static_cast<int>(std::floor(fy)), 0, g.ny - 2);
  const double a = std::clamp(fx - i, 0.0, 1.0), b = std::clamp(fy - j, 0.0, 1.0);
  double sum = 0, weight = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const double v = g.at(i + di, j + dj);
      if (!std::isfinite(v)) continue;
      const double w = (di ? a : 1 - a) * (dj ? b : 1 - b) + 1e-12;
      sum += w * v, weight += w;
    }
  return weight > 0 ? sum / weight : 0.0;
}

// The integration grid over the prior's footprint: dh (the height
// correction, 0 where the prior is, NaN outside), the prior's surface at each
// node and the node's unknown (-1 outside).
struct IntegrationGrid {
  GridMap dh;
  std::vector<int> unknown;
  std::vector<SurfacePoint> surface;
  int count = 0;
  size_t nodes() const { return dh.values.size(); }
};

IntegrationGrid MakeIntegrationGrid(const HeightField& field, const mesh::TriMesh& prior, double grid_mm) {
  const Eigen::Vector2d lo = prior.V.leftCols<2>().colwise().minCoeff().transpose();
  const Eigen::Vector2d hi = prior.V.leftCols<2>().colwise().maxCoeff().transpose();
  IntegrationGrid g;
  GridMap& dh = g.dh;
  dh.x0 = lo.x(), dh.y0 = lo.y(), dh.spacing = grid_mm;
  dh.nx = static_cast<int>(std::floor((hi.x() - lo.x()) / grid_mm)) + 1;
  dh.ny = static_cast<int>(std::floor((hi.y() - lo.y()) / grid_mm)) + 1;
  if (dh.nx < 2 || dh.ny < 2) throw Error("prior: its footprint is smaller than two grid cells of " + Str(grid_mm) + " mm");
  const size_t nodes = static_cast<size_t>(dh.nx) * dh.ny;
  dh.values.assign(nodes, std::nan(""));
  g.unknown.assign(nodes, -1);
  g.surface.resize(nodes);
  for (int j = 0; j < dh.ny; ++j)
    for (int i = 0; i < dh.nx; ++i) {
      const auto s = field.At(dh.x0 + i * dh.spacing, dh.y0 + j * dh.spacing);
      if (!s) continue;
      const size_t k = static_cast<size_t>(j) * dh.nx + i;
      g.surface[k] = *s;
      g.unknown[k] = g.count++;
      dh.values[k] = 0;
    }
  return g;
}

// The measured normal at each node's corrected surface point.
void MeasureNodes(const IntegrationGrid& g, const NormalSampler& sampler, std::vector<std::optional<Measurement>>* node) {
  const GridMap& dh = g.dh;
  tbb::parallel_for(size_t{0}, g.nodes(), [&](size_t k) {
    (*node)[k].reset();
    if (g.unknown[k] < 0) return;
    const double x = dh.x0 + (k % dh.nx) * dh.spacing, y = dh.y0 + (k / dh.nx) * dh.spacing;
    (*node)[k] = sampler.At(Eigen::Vector3d(x, y, g.surface[k].z + dh.values[k]));
  });
}

// One least-squares integration of the measured slopes: slope differences
// along grid edges, a weak membrane where data are missing, a tiny pull to
// zero for the free piston. Returns the largest change of dh (mm).
double UpdateHeights(const std::vector<std::optional<Measurement>>& node, double smoothness, IntegrationGrid* grid) {
  GridMap& dh = grid->dh;
  const std::vector<int>& unknown = grid->unknown;
  const std::vector<SurfacePoint>& surface = grid->surface;
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<double> rhs, weights;
  auto edge = [&](size_t a, size_t b, int axis) {
    if (unknown[a] < 0 || unknown[b] < 0) return;
    double target = 0, weight = smoothness;
    if (node[a] && node[b]) {
      const double da = Slope(node[a]->normal, axis) - Slope(surface[a].normal, axis);
      const double db = Slope(node[b]->normal, axis) - Slope(surface[b].normal, axis);
      target = 0.5 * (da + db) * dh.spacing;
      weight = std::max(1e-3, std::min(node[a]->confidence, node[b]->confidence));
    }
    const int row = static_cast<int>(rhs.size());
    triplets.emplace_back(row, unknown[b], 1.0);
    triplets.emplace_back(row, unknown[a], -1.0);
    rhs.push_back(target);
    weights.push_back(weight);
  };
  for (int j = 0; j < dh.ny; ++j)
    for (int i = 0; i < dh.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * dh.nx + i;
      if (i + 1 < dh.nx) edge(k, k + 1, 0);
      if (j + 1 < dh.ny) edge(k, k + dh.nx, 1);
    }
  const int edges = static_cast<int>(rhs.size());
  Eigen::SparseMatrix<double> A(edges, grid->count);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::VectorXd b = Eigen::Map<Eigen::VectorXd>(rhs.data(), edges);
  Eigen::VectorXd w = Eigen::Map<Eigen::VectorXd>(weights.data(), edges);
  Eigen::SparseMatrix<double> normal = A.transpose() * w.asDiagonal() * A;
  for (int u = 0; u < grid->count; ++u) normal.coeffRef(u, u) += 1e-8;
  const Eigen::VectorXd right = A.transpose() * w.asDiagonal() * b;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  if (solver.info() != Eigen::Success) throw std::runtime_error("deflect: the slope integration's normal equations did not factorise");
  const Eigen::VectorXd x = solver.solve(right);
  double change = 0;
  for (size_t k = 0; k < grid->nodes(); ++k) {
    if (unknown[k] < 0) continue;
    change = std::max(change, std::abs(x[unknown[k]] - dh.values[k]));
    dh.values[k] = x[unknown[k]];
  }
  return change;
}

// The height and slope maps on the grid, where a node was measured.
void FillGridMaps(const IntegrationGrid& g, const std::vector<std::optional<Measurement>>& node, DecodeResult* result) {
  GridMap empty = g.dh;
  empty.values.assign(g.nodes(), std::nan(""));
  result->height_um = result->slope_x_urad = result->slope_y_urad = result->slope_urad = empty;
  std::vector<double> heights;
  for (size_t k = 0; k < g.nodes(); ++k) {
    if (!node[k]) continue;
    const Eigen::Vector3d n = node[k]->normal, n0 = g.surface[k].normal;
    result->height_um.values[k] = g.dh.values[k] * 1000;
    heights.push_back(g.dh.values[k] * 1000);
    result->slope_x_urad.values[k] = (std::atan(Slope(n, 0)) - std::atan(Slope(n0, 0))) * 1e6;
    result->slope_y_urad.values[k] = (std::atan(Slope(n, 1)) - std::atan(Slope(n0, 1))) * 1e6;
    result->slope_urad.values[k] = std::atan2(n.cross(n0).norm(), n.dot(n0)) * 1e6;
  }
  double h2 = 0;
  for (double h : heights) h2 += h * h;
  result->height_rms_um = heights.empty() ? 0 : std::sqrt(h2 / heights.size());
  result->height_pv_um = heights.empty() ? 0 : *std::max_element(heights.begin(), heights.end()) - *std::min_element(heights.begin(), heights.end());
}

// The prior corrected by dh, with the measured normals where measured, and
// the slope error and confidence statistics over its vertices.
void CorrectPrior(const mesh::TriMesh& prior, const HeightField& field, const IntegrationGrid& g, const NormalSampler& sampler,
                  DecodeResult* result) {
  result->mirror = prior;
  if (!result->mirror.HasNormals()) result->mirror.N = field.Mesh().N;
  const int V = prior.NumVertices();
  result->measured.assign(V, false);
  result->confidence.assign(V, 0);
  std::vector<double> slope2, confidences;
  for (int v = 0; v < V; ++v) {
    const double x = prior.V(v, 0), y = prior.V(v, 1);
    const double z = prior.V(v, 2) + Bilinear(g.dh, x, y);
    result->mirror.V(v, 2) = z;
    const auto m = sampler.At(Eigen::Vector3d(x, y, z));
    if (!m) continue;
    const Eigen::Vector3d n0 = result->mirror.N.row(v).transpose().normalized();
    result->mirror.N.row(v) = m->normal.transpose();
    result->measured[v] = true;
    result->confidence[v] = m->confidence;
    const double angle = std::atan2(m->normal.cross(n0).norm(), m->normal.dot(n0)) * 1e6;
    slope2.push_back(angle * angle);
    confidences.push_back(m->confidence);
  }
  result->coverage = V ? static_cast<double>(slope2.size()) / V : 0;
  if (slope2.empty())
    throw Error("deflect: no vertex of the prior is seen with decoded fringes; is the prior in the rig's frame (the fixture frame of reference.markers)?");
  double sum = 0;
  for (double s : slope2) sum += s;
  result->slope_rms_urad = std::sqrt(sum / slope2.size());
  result->confidence_median = Quantile(confidences, 0.5);
  result->confidence_p10 = Quantile(confidences, 0.1);
}

}  // namespace

void DecodeOptions::Check() const {
  if (!(grid_mm > 0.1 && grid_mm <= 100)) throw Error("decode.grid_mm = " + Str(grid_mm) + ": must be in (0.1, 100]");
  if (max_iterations < 1 || max_iterations > 100) throw Error("decode.max_iterations = " + std::to_string(max_iterations) + ": must be in [1, 100]");
  if (!(tolerance_um > 0)) throw Error("decode.tolerance_um = " + Str(tolerance_um) + ": must be > 0");
  if (!(smoothness > 0 && smoothness <= 1)) throw Error("decode.smoothness = " + Str(smoothness) + ": must be in (0, 1]");
  phase.Check();
}

DecodeResult Decode(const std::filesystem::path& rig_folder, const mesh::TriMesh& prior, const DecodeOptions& o) {
  o.Check();
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const Rig rig = LoadRig(rig_folder / "rig.json");
  if (!rig.calibrated)
    throw Error((rig_folder / "rig.json").string() + ": calibrated = false: the camera and screen poses are unknown; run `anamorph deflect calibrate " +
                rig_folder.string() + "` first");
  say("response curve from the grey levels");
  const ResponseCurve response = FitResponse(rig_folder / "reference", rig, o.phase);
  say("phase and unwrapping");
  const ScreenMap map = DecodeScreen(rig_folder / "measure", rig, rig.fringes, response, o.phase);
  const HeightField field(prior);
  const NormalSampler sampler(rig, map);
  IntegrationGrid grid = MakeIntegrationGrid(field, prior, o.grid_mm);
  std::vector<std::optional<Measurement>> node(grid.nodes());

  DecodeResult result;
  result.valid_pixels = map.valid;
  for (int iteration = 1; iteration <= o.max_iterations; ++iteration) {
    MeasureNodes(grid, sampler, &node);
    const double change = UpdateHeights(node, o.smoothness, &grid);
    result.iterations = iteration;
    result.last_change_um = change * 1000;
    say("iteration " + std::to_string(iteration) + ": height correction changed by " + Str(change * 1000) + " um");
    if (change * 1000 < o.tolerance_um) break;
  }
  MeasureNodes(grid, sampler, &node);
  FillGridMaps(grid, node, &result);
  CorrectPrior(prior, field, grid, sampler, &result);
  return result;
}

}  // namespace anamorph::deflect
