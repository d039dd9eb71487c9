// Global smooth mirror model: algebraic sphere start, Ceres geometric
// refinement with a Cauchy loss, then a cross-validated residual height field
// (Zernike on a disk, Legendre on a rectangle).
#include "anamorph/scan/fit.h"

#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/statistics.h"
#include "threads.h"
#include "anamorph/scan/aperture.h"
#include "anamorph/scan/height_field.h"
#include "residual_basis.h"

namespace anamorph::scan {
namespace {

// Residual of one point against the base conic, approximately its orthogonal
// distance: vertical gap divided by sqrt(1 + |grad|^2).
struct ConicResidual {
  ConicResidual(double x, double y, double z) : x_(x), y_(y), z_(z) {}
  template <typename T>
  bool operator()(const T* p, T* r) const {
    // p = x0, y0, z0, c, k
    const T dx = T(x_) - p[0], dy = T(y_) - p[1];
    const T s = dx * dx + dy * dy;
    const T q = (T(1) + p[4]) * p[3] * p[3];
    T w = T(1) - q * s;
    if (w < T(1e-12)) w = T(1e-12);
    const T u = sqrt(w);
    const T sag = p[3] * s / (T(1) + u);
    const T dsag = p[3] / (T(1) + u) + p[3] * s * q / (T(2) * u * (T(1) + u) * (T(1) + u));
    const T g2 = T(4) * s * dsag * dsag;
    r[0] = (T(z_) - p[2] - sag) / sqrt(T(1) + g2);
    return true;
  }
  double x_, y_, z_;
};

double RobustSigma(const std::vector<double>& r) {
  const double med = Median(r);
  std::vector<double> dev(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) dev[i] = std::abs(r[i] - med);
  return 1.4826 * Median(dev);
}

struct ResidualFit {
  int order = -1;
  std::vector<double> coeff;
  std::vector<int> cv_orders;
  std::vector<double> cv_rms;
  Eigen::MatrixXd gram;  // of the chosen order
  double rms = 0;
};

// Cross-validated least squares of d over the residual basis at (u, v).
ResidualFit FitResidual(bool round, const Eigen::MatrixX2d& uv, const Eigen::VectorXd& d, const FitOptions& o) {
  ResidualFit fit;
  const int max_order = o.max_order;
  const int min_order = std::min(o.min_order, max_order);
  const ResidualBasis basis(round, max_order);
  const int M = basis.count();
  const int K = o.folds;
  const Eigen::Index N = uv.rows();
  std::vector<Eigen::MatrixXd> G(K, Eigen::MatrixXd::Zero(M, M));
  std::vector<Eigen::VectorXd> b(K, Eigen::VectorXd::Zero(M));
  std::vector<double> s(K, 0.0);
  std::vector<Eigen::Index> count(K, 0);
  constexpr int kChunk = 1024;
  for (int f = 0; f < K; ++f) {
    // Rows of fold f are i = f, f + K, ... (the points are already shuffled).
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = f; i < N; i += K) rows.push_back(i);
    count[f] = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd A(kChunk, M);
    Eigen::VectorXd y(kChunk);
    for (std::size_t start = 0; start < rows.size(); start += kChunk) {
      const int n = static_cast<int>(std::min<std::size_t>(kChunk, rows.size() - start));
      for (int r = 0; r < n; ++r) {
        const Eigen::Index i = rows[start + r];
        Eigen::RowVectorXd z(M);
        basis.Evaluate(uv(i, 0), uv(i, 1), z.data());
        A.row(r) = z;
        y[r] = d[i];
      }
      G[f].selfadjointView<Eigen::Lower>().rankUpdate(A.topRows(n).transpose());
      b[f] += A.topRows(n).transpose() * y.head(n);
      s[f] += y.head(n).squaredNorm();
    }
    G[f] = G[f].selfadjointView<Eigen::Lower>();
  }
  Eigen::MatrixXd G_all = Eigen::MatrixXd::Zero(M, M);
  Eigen::VectorXd b_all = Eigen::VectorXd::Zero(M);
  double s_all = 0;
  for (int f = 0; f < K; ++f) G_all += G[f], b_all += b[f], s_all += s[f];
  auto solve = [](const Eigen::MatrixXd& A, const Eigen::VectorXd& rhs) {
    const double ridge = 1e-10 * A.trace() / A.rows();
    Eigen::MatrixXd R = A;
    R.diagonal().array() += ridge;
    return Eigen::VectorXd(R.ldlt().solve(rhs));
  };
  double best = std::numeric_limits<double>::infinity();
  for (int n = min_order; n <= max_order; ++n) {
    const int m = ResidualCount(n);
    if (m * 3 > N) break;  // too few points for this order
    double sse = 0;
    for (int f = 0; f < K; ++f) {
      const Eigen::VectorXd a = solve((G_all - G[f]).topLeftCorner(m, m), (b_all - b[f]).head(m));
      sse += a.dot(G[f].topLeftCorner(m, m) * a) - 2 * a.dot(b[f].head(m)) + s[f];
    }
    const double rms = std::sqrt(std::max(0.0, sse) / N);
    fit.cv_orders.push_back(n);
    fit.cv_rms.push_back(rms);
    if (rms < best) best = rms, fit.order = n;
  }
  if (fit.order < 0) return fit;
  const int m = ResidualCount(fit.order);
  const Eigen::VectorXd a = solve(G_all.topLeftCorner(m, m), b_all.head(m));
  fit.coeff.assign(a.data(), a.data() + m);
  fit.gram = G_all.topLeftCorner(m, m);
  const double sse = a.dot(fit.gram * a) - 2 * a.dot(b_all.head(m)) + s_all;
  fit.rms = std::sqrt(std::max(0.0, sse) / N);
  return fit;
}

}  // namespace

void FitOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& value, const std::string& rule) {
    throw Error("fit." + field + " = " + value + ": " + rule);
  };
  if (model != "sphere" && model != "conic") fail("model", "'" + model + "'", "must be 'sphere' or 'conic'");
  if (aperture != "auto" && aperture != "round" && aperture != "rectangle")
    fail("aperture", "'" + aperture + "'", "must be 'auto', 'round' or 'rectangle'");
  if (max_order < -1 || max_order > 40) fail("max_order", std::to_string(max_order), "must be in [-1, 40]");
  if (min_order < 0) fail("min_order", std::to_string(min_order), "must be >= 0");
  if (folds < 2) fail("folds", std::to_string(folds), "must be >= 2");
  if (max_points < 100) fail("max_points", std::to_string(max_points), "must be >= 100");
  if (!(robust_scale_mm > 0)) fail("robust_scale_mm", std::to_string(robust_scale_mm), "must be > 0");
  if (!(outlier_sigmas > 1)) fail("outlier_sigmas", std::to_string(outlier_sigmas), "must be > 1");
  if (!(aperture_radius_mm >= 0)) fail("aperture_radius_mm", std::to_string(aperture_radius_mm), "must be >= 0");
  if (!(up.norm() > 0)) fail("up", "(0, 0, 0)", "must be a non-zero vector");
  if (!(max_folded_fraction >= 0 && max_folded_fraction < 1))
    fail("max_folded_fraction", std::to_string(max_folded_fraction), "must be in [0, 1)");
  if (!(figure_area_share > 0 && figure_area_share <= 1))
    fail("figure_area_share", std::to_string(figure_area_share), "must be in (0, 1]");
  if (threads < 0) fail("threads", std::to_string(threads), "must be >= 0 (0: all cores)");
}

Eigen::VectorXd Residuals(const SurfaceModel& model, const Points& world_points) {
  const Eigen::Isometry3d mirror_from_world = model.world_from_mirror.inverse();
  const Points q = (world_points * mirror_from_world.linear().transpose()).rowwise() +
                   mirror_from_world.translation().transpose();
  Eigen::MatrixX2d xy = q.leftCols(2);
  Eigen::VectorXd h;
  model.Evaluate(xy, &h, nullptr);
  Eigen::VectorXd r = q.col(2) - h;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (!model.InAperture(q(i, 0), q(i, 1))) r[i] = std::numeric_limits<double>::quiet_NaN();
  return r;
}

namespace {

// A random subset of at most o.max_points, shuffled (the cross-validation
// folds rely on the shuffle).
Points ShuffledSubset(const Points& world_points, const FitOptions& o) {
  std::vector<Eigen::Index> order(world_points.rows());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(o.seed);
  std::shuffle(order.begin(), order.end(), rng);
  if (static_cast<int>(order.size()) > o.max_points) order.resize(o.max_points);
  Points P(order.size(), 3);
  for (std::size_t i = 0; i < order.size(); ++i) P.row(i) = world_points.row(order[i]);
  return P;
}

// Mirror frame: +Z along the fit axis, X along the largest-variance axis;
// the origin at the mean, or on the aperture hint's axis. Returns the points
// in that frame.
Points ToMirrorFrame(const Points& P, const FitAxis& fit_axis, const FitOptions& o, SurfaceModel& model) {
  const Eigen::RowVector3d mean = P.colwise().mean();
  const Points C = P.rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C.transpose() * C);
  const Eigen::Vector3d ez = fit_axis.axis;
  Eigen::Vector3d ex = eig.eigenvectors().col(2);
  if (std::abs(ex.dot(ez)) > 0.9) ex = eig.eigenvectors().col(1);
  ex = (ex - ex.dot(ez) * ez).normalized();
  const Eigen::Vector3d ey = ez.cross(ex);
  model.world_from_mirror.linear().col(0) = ex;
  model.world_from_mirror.linear().col(1) = ey;
  model.world_from_mirror.linear().col(2) = ez;
  Eigen::Vector3d origin = mean.transpose();
  if (o.aperture_center.allFinite()) {
    // Keep the origin on the mirror, below/above the hint along the axis.
    origin = o.aperture_center + ez * ez.dot(mean.transpose() - o.aperture_center);
  }
  model.world_from_mirror.translation() = origin;
  const Eigen::Matrix3d Rt = model.world_from_mirror.linear().transpose();
  return (P.rowwise() - origin.transpose()) * Rt.transpose();
}

// When no frame makes the mirror a height field: keeps the single-valued
// part of Q, and says so.
void DropFoldedPoints(const FitAxis& fit_axis, Points& Q, FitSummary& sum) {
  std::vector<char> folded;
  CheckHeightField(Q, &folded);
  Points kept(Q.rows(), 3);
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    if (!folded[i]) kept.row(at++) = Q.row(i);
  sum.points_folded = static_cast<int>(Q.rows() - at);
  kept.conservativeResize(at, 3);
  Q = std::move(kept);
  sum.height_field = false;
  sum.warnings.push_back(
      "the mirror is not a height field in any fit frame tried: " + Percent(fit_axis.folded_fraction) +
      " of the aperture cells hold several surface heights (fold-over or walls steeper than about 80 deg) along "
      "the best axis found; the " + std::to_string(sum.points_folded) +
      " points there were left out and the model, mesh and normals are a height field over the single-valued "
      "part only; scan and fit the mirror in parts");
  if (Q.rows() < 50) throw Error("mirror fit: fewer than 50 points left outside the folded part of the mirror");
}

// Algebraic sphere start: A |p|^2 + B x + C y + D z + E = 2 z (stable for planes).
void AlgebraicSphereStart(const Points& Q, SurfaceModel& model) {
  const Eigen::Index N = Q.rows();
  Eigen::MatrixXd A(N, 5);
  Eigen::VectorXd rhs(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    A.row(i) << Q.row(i).squaredNorm(), Q(i, 0), Q(i, 1), Q(i, 2), 1.0;
    rhs[i] = 2 * Q(i, 2);
  }
  const Eigen::VectorXd s = A.colPivHouseholderQr().solve(rhs);
  const double a = s[0];
  if (std::abs(a) > 1e-9) {
    const Eigen::Vector3d center = -Eigen::Vector3d(s[1], s[2], s[3] - 2) / (2 * a);
    const double r2 = center.squaredNorm() - s[4] / a;
    const double R = std::sqrt(std::max(r2, 1e-6));
    const double mean_z = Q.col(2).mean();
    model.curvature = (center.z() > mean_z ? 1.0 : -1.0) / R;
    model.x0 = center.x(), model.y0 = center.y(), model.z0 = center.z() - 1.0 / model.curvature;
  } else {
    model.curvature = 0, model.x0 = 0, model.y0 = 0, model.z0 = Q.col(2).mean();
  }
}

// Geometric refinement of the base conic with a Cauchy loss (on at most 50k points).
void RefineBaseConic(const Points& Q, const FitOptions& o, SurfaceModel& model) {
  const Eigen::Index n = std::min<Eigen::Index>(Q.rows(), 50000);
  double p[5] = {model.x0, model.y0, model.z0, model.curvature, 0.0};
  std::vector<double> r0(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ConicResidual res(Q(i, 0), Q(i, 1), Q(i, 2));
    res(p, &r0[i]);
  }
  const double scale = std::max(o.robust_scale_mm, 3 * RobustSigma(r0));
  ceres::Problem problem;
  for (Eigen::Index i = 0; i < n; ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ConicResidual, 1, 5>(new ConicResidual(Q(i, 0), Q(i, 1), Q(i, 2))),
                             new ceres::CauchyLoss(scale), p);
  if (o.model == "sphere") problem.SetManifold(p, new ceres::SubsetManifold(5, {4}));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.num_threads = ResolveThreads(o.threads);
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  model.x0 = p[0], model.y0 = p[1], model.z0 = p[2], model.curvature = p[3], model.conic = p[4];
}

void FitModelAperture(const Eigen::MatrixX2d& xy, const FitOptions& o, SurfaceModel& model, FitSummary& sum) {
  ApertureOptions ao;
  ao.shape = o.aperture;
  ao.radius_mm = o.aperture_radius_mm;
  if (o.aperture_center.allFinite()) ao.center = Eigen::Vector2d::Zero();  // the origin is on the hint's axis
  const Aperture ap = FitAperture(xy, ao);
  model.aperture = ap.shape;
  model.xc = ap.center.x(), model.yc = ap.center.y();
  if (ap.shape == "rectangle") {
    model.half_x = ap.half_x_mm, model.half_y = ap.half_y_mm, model.aperture_angle = ap.angle;
    model.aperture_radius = std::hypot(ap.half_x_mm, ap.half_y_mm);
  } else {
    model.aperture_radius = ap.radius_mm;
  }
  sum.disk_coverage = ap.disk_coverage, sum.rect_coverage = ap.rect_coverage;
}

// The residual height field over the aperture, d = Q.z - base conic, with
// two passes of outlier rejection on the full model's residuals. `inlier`
// comes in with the first rejection and leaves with the last.
ResidualFit FitResidualRejectingOutliers(const Points& Q, const Eigen::MatrixX2d& xy, const Eigen::VectorXd& d,
                                         const std::vector<char>& inside, const FitOptions& o, SurfaceModel& model,
                                         std::vector<char>& inlier) {
  const Eigen::Index N = Q.rows();
  ResidualFit zf;
  for (int pass = 0; pass < 2 && o.max_order >= 0; ++pass) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < N; ++i)
      if (inlier[i]) rows.push_back(i);
    Eigen::MatrixX2d uv(rows.size(), 2);
    Eigen::VectorXd dd(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      uv.row(r) = model.ToUnit(xy(rows[r], 0), xy(rows[r], 1)).transpose();
      dd[r] = d[rows[r]];
    }
    zf = FitResidual(model.Round(), uv, dd, o);
    model.residual_order = zf.order;
    model.residual = zf.coeff;
    Eigen::VectorXd h;
    model.Evaluate(xy, &h, nullptr);
    std::vector<double> res;
    for (Eigen::Index i = 0; i < N; ++i)
      if (inside[i]) res.push_back(Q(i, 2) - h[i]);
    const double med = Median(res), sigma = RobustSigma(res);
    for (Eigen::Index i = 0; i < N; ++i)
      inlier[i] = inside[i] && std::abs(Q(i, 2) - h[i] - med) <= o.outlier_sigmas * sigma;
  }
  return zf;
}

// The fit's figures: rms over the inliers inside the aperture, the model's
// shape and size.
void SummariseFit(const Points& Q, const Eigen::MatrixX2d& xy, const std::vector<char>& inside, const std::vector<char>& inlier,
                  const SurfaceModel& model, const ResidualFit& zf, FitSummary& sum) {
  Eigen::VectorXd h;
  model.Evaluate(xy, &h, nullptr);
  double sse = 0;
  int used = 0, rejected = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    if (!inside[i]) continue;
    if (inlier[i]) {
      sse += (Q(i, 2) - h[i]) * (Q(i, 2) - h[i]);
      ++used;
    } else {
      ++rejected;
    }
  }
  sum.points_used = used;
  sum.points_rejected = rejected;
  sum.rms_mm = used ? std::sqrt(sse / used) : 0;
  sum.residual_order = model.residual_order;
  sum.aperture = model.aperture;
  sum.basis = model.Basis();
  sum.cv_orders = zf.cv_orders;
  sum.cv_rms_mm = zf.cv_rms;
  sum.sphere_radius_mm = model.SphereRadius();
  sum.sphere_center_mm = model.world_from_mirror * model.SphereCenter();
  sum.focal_length_mm = sum.sphere_radius_mm / 2;
  sum.conic_constant = model.conic;
  sum.aperture_diameter_mm = 2 * model.aperture_radius;
  sum.aperture_size_mm = model.Round() ? Eigen::Vector2d::Constant(2 * model.aperture_radius)
                                       : Eigen::Vector2d(2 * model.half_x, 2 * model.half_y);
  sum.aperture_angle_deg = model.Round() ? 0.0 : model.aperture_angle * 180 / M_PI;
}

// Slope standard error from the coefficient covariance sigma^2 G^-1, and
// the steepest slope, on a grid over the aperture.
void SummariseSlopes(const SurfaceModel& model, const ResidualFit& zf, const FitOptions& o, FitSummary& sum) {
  const int m = model.residual_order >= 0 ? ResidualCount(model.residual_order) : 0;
  Eigen::MatrixXd cov;
  if (m > 0) cov = sum.rms_mm * sum.rms_mm * zf.gram.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  const ResidualBasis basis(model.Round(), std::max(model.residual_order, 0));
  const Eigen::Matrix2d J = model.UnitJacobian();
  std::vector<double> z(basis.count()), zu(basis.count()), zv(basis.count());
  double var_sum = 0, max_slope = 0, angle_sum = 0;
  int samples = 0, central = 0;
  // The central share by area: the disk of radius sqrt(share), or the
  // rectangle of half sides sqrt(share) in unit coordinates.
  const double inner = std::sqrt(o.figure_area_share);
  for (int iy = -30; iy <= 30; ++iy)
    for (int ix = -30; ix <= 30; ++ix) {
      const double u = ix / 30.0, v = iy / 30.0;
      if (model.Round() && u * u + v * v > 1) continue;
      const Eigen::Vector2d p = model.FromUnit(u, v);
      max_slope = std::max(max_slope, model.Gradient(p.x(), p.y()).norm());
      if (m > 0) {
        basis.Evaluate(u, v, z.data(), zu.data(), zv.data());
        const Eigen::Map<const Eigen::VectorXd> gu(zu.data(), m), gv(zv.data(), m);
        // Slope components d/dx, d/dy of the residual as linear forms of the coefficients.
        const Eigen::VectorXd sx = J(0, 0) * gu + J(1, 0) * gv, sy = J(0, 1) * gu + J(1, 1) * gv;
        const double var = sx.dot(cov * sx) + sy.dot(cov * sy);
        var_sum += var;
        const bool in_figure =
            model.Round() ? u * u + v * v <= inner * inner : std::abs(u) <= inner && std::abs(v) <= inner;
        if (in_figure) angle_sum += std::sqrt(M_PI / 4 * var), ++central;
      }
      ++samples;
    }
  sum.slope_error_mrad = 1000 * std::sqrt(var_sum / std::max(samples, 1));
  sum.normal_error_predicted_deg = angle_sum / std::max(central, 1) * 180 / M_PI;
  sum.max_slope_deg = std::atan(max_slope) * 180 / M_PI;
  if (sum.max_slope_deg > 60)
    sum.warnings.push_back("steepest model slope " + Fixed(sum.max_slope_deg, 1) +
                           " deg > 60 deg: few points per area near the rim, normals there are less certain; "
                           "a fit frame closer to the local normal (scanning and fitting in parts) helps");
}

}  // namespace

SurfaceModel FitSurface(const Points& world_points, const FitOptions& o, FitSummary* summary) {
  o.Check();
  if (world_points.rows() < 50)
    throw Error("mirror fit: only " + std::to_string(world_points.rows()) +
                " points left on the mirror (need >= 50); check the crop, the die diameter and the cleaning options");
  FitSummary sum;
  sum.model = o.model;
  const Points P = ShuffledSubset(world_points, o);

  // The frame: the least-variance axis facing `up`, or, when the points fold
  // over in it, the fallback axis of height_field.h.
  const FitAxis fit_axis = ChooseFitAxis(P, o.up, o.max_folded_fraction);
  SurfaceModel model;
  Points Q = ToMirrorFrame(P, fit_axis, o, model);
  sum.folded_fraction = fit_axis.folded_fraction;
  sum.frame_tilt_deg = fit_axis.tilt_deg;
  if (fit_axis.tilt_deg > 1e-9 && fit_axis.height_field)
    sum.warnings.push_back("the mirror folds over along its least-variance axis (" +
                           Percent(fit_axis.pca_folded_fraction) + " of the aperture cells hold several heights); " +
                           "fitted as a height field along an axis tilted by " + Fixed(fit_axis.tilt_deg, 1) +
                           " deg from it, in which it is single-valued");
  if (!fit_axis.height_field) DropFoldedPoints(fit_axis, Q, sum);
  const Eigen::Index N = Q.rows();

  AlgebraicSphereStart(Q, model);
  RefineBaseConic(Q, o, model);

  // Residual heights over the base conic.
  const Eigen::MatrixX2d xy = Q.leftCols(2);
  Eigen::VectorXd base;
  {
    SurfaceModel b = model;
    b.residual_order = -1;
    b.Evaluate(xy, &base, nullptr);
  }
  const Eigen::VectorXd d = Q.col(2) - base;
  sum.base_rms_mm = std::sqrt(d.squaredNorm() / N);

  FitModelAperture(xy, o, model, sum);
  std::vector<char> inside(N);
  for (Eigen::Index i = 0; i < N; ++i) inside[i] = model.InAperture(xy(i, 0), xy(i, 1));
  std::vector<char> inlier(N, 1);
  {
    std::vector<double> dv(d.data(), d.data() + N);
    const double med = Median(dv), sigma = RobustSigma(dv);
    for (Eigen::Index i = 0; i < N; ++i) inlier[i] = inside[i] && std::abs(d[i] - med) <= 3 * o.outlier_sigmas * sigma;
  }
  const ResidualFit zf = FitResidualRejectingOutliers(Q, xy, d, inside, o, model, inlier);
  SummariseFit(Q, xy, inside, inlier, model, zf, sum);
  SummariseSlopes(model, zf, o, sum);
  if (summary) *summary = sum;
  return model;
}

}  // namespace anamorph::scan
