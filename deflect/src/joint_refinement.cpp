#include "joint_refinement.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <type_traits>
#include <cmath>

namespace anamorph::deflect {
namespace {

// Intrinsics block: fx fy cx cy k1 k2 p1 p2 k3 (OpenCV's model, as Camera::Project).
template <typename T>
void Project(const T* k, const T* point, T* uv) {
  const T x = point[0] / point[2], y = point[1] / point[2], r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  const T xd = x * radial + T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

// Pose block: angle-axis (3) and translation (3) of target_from_source.
template <typename T>
void Transform(const T* pose, const T* in, T* out) {
  ceres::AngleAxisRotatePoint(pose, in, out);
  for (int i = 0; i < 3; ++i) out[i] += pose[3 + i];
}

template <typename T>
void ProjectWorld(const T* k, const T* camera_from_world, const Eigen::Vector3d& world, T* uv) {
  const T p[3] = {T(world.x()), T(world.y()), T(world.z())};
  T c[3];
  Transform(camera_from_world, p, c);
  Project(k, c, uv);
}

struct CornerCost {
  Eigen::Vector3d board;
  Eigen::Vector2d pixel;
  double weight;
  template <typename T>
  bool operator()(const T* k, const T* camera_from_board, T* r) const {
    T uv[2];
    ProjectWorld(k, camera_from_board, board, uv);
    r[0] = weight * (uv[0] - pixel.x());
    r[1] = weight * (uv[1] - pixel.y());
    return true;
  }
};

struct EdgeCost {
  MarkerEdgeObservation o;
  double weight;
  template <typename T>
  bool operator()(const T* k, const T* camera_from_world, const T* offset, T* r) const {
    const Eigen::Vector3d side = o.to - o.from;
    T uv[2], ahead[2], behind[2], middle[2];
    ProjectWorld(k, camera_from_world, o.from + o.along * side, uv);
    ProjectWorld(k, camera_from_world, o.from + (o.along + 0.02) * side, ahead);
    ProjectWorld(k, camera_from_world, o.from + (o.along - 0.02) * side, behind);
    ProjectWorld(k, camera_from_world, o.centre, middle);
    const T dx = ahead[0] - behind[0], dy = ahead[1] - behind[1];
    const T length = ceres::sqrt(dx * dx + dy * dy);
    T nx = dy / length, ny = -dx / length;
    if (nx * (uv[0] - middle[0]) + ny * (uv[1] - middle[1]) < T(0)) nx = -nx, ny = -ny;  // outwards
    r[0] = weight * (nx * (o.pixel.x() - uv[0]) + ny * (o.pixel.y() - uv[1]) - offset[0]);
    return true;
  }
};

struct ReflectionCost {
  ReflectionObservation o;
  double mirror_z, weight;
  template <typename T>
  bool operator()(const T* k, const T* camera_from_world, const T* world_from_screen, T* r) const {
    const T s[3] = {T(o.screen_mm.x()), T(o.screen_mm.y()), T(0)};
    T w[3];
    Transform(world_from_screen, s, w);
    const T mirrored[3] = {w[0], w[1], T(2 * mirror_z) - w[2]};  // the screen point seen in the flat mirror
    T c[3], uv[2];
    Transform(camera_from_world, mirrored, c);
    Project(k, c, uv);
    r[0] = weight * (uv[0] - o.pixel.x());
    r[1] = weight * (uv[1] - o.pixel.y());
    return true;
  }
};

void ToBlock(const Eigen::Isometry3d& T, double* block) {
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) block[i] = v[i], block[3 + i] = T.translation()[i];
}

Eigen::Isometry3d FromBlock(const double* block) {
  const Eigen::Vector3d v(block[0], block[1], block[2]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (v.norm() > 0) T.linear() = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(block[3], block[4], block[5]);
  return T;
}

template <typename Cost, int N>
double Rms(const std::vector<Cost>& costs, const std::vector<std::vector<const double*>>& blocks) {
  double sum = 0;
  for (size_t i = 0; i < costs.size(); ++i) {
    double r[N];
    Cost c = costs[i];
    c.weight = 1;
    if constexpr (N == 1) c(blocks[i][0], blocks[i][1], blocks[i][2], r);
    else if constexpr (std::is_same_v<Cost, CornerCost>) c(blocks[i][0], blocks[i][1], r);
    else c(blocks[i][0], blocks[i][1], blocks[i][2], r);
    for (int j = 0; j < N; ++j) sum += r[j] * r[j];
  }
  return costs.empty() ? 0 : std::sqrt(sum / costs.size() / N);
}

}  // namespace

RefinementSummary RefineJointly(CalibrationObservations* obs, Camera* camera, Screen* screen) {
  double k[9] = {camera->fx, camera->fy, camera->cx, camera->cy, camera->k1, camera->k2, camera->p1, camera->p2, camera->k3};
  double cam[6], scr[6], offset = 0;
  ToBlock(camera->world_from_camera.inverse(), cam);
  ToBlock(screen->world_from_screen, scr);
  std::vector<std::array<double, 6>> boards(obs->views.size());
  for (size_t v = 0; v < obs->views.size(); ++v) ToBlock(obs->views[v].camera_from_board, boards[v].data());

  // The observations with the blocks they read, for the RMS of each term.
  std::vector<CornerCost> corners;
  std::vector<std::vector<const double*>> corner_blocks;
  for (size_t v = 0; v < obs->views.size(); ++v)
    for (size_t i = 0; i < obs->views[v].board.size(); ++i) {
      corners.push_back({obs->views[v].board[i], obs->views[v].pixels[i], 1});
      corner_blocks.push_back({k, boards[v].data()});
    }
  std::vector<EdgeCost> edges;
  for (const auto& e : obs->edges) edges.push_back({e, 1});
  const std::vector<std::vector<const double*>> edge_blocks(edges.size(), {k, cam, &offset});
  std::vector<ReflectionCost> reflections;
  for (const auto& f : obs->reflections) reflections.push_back({f, obs->mirror_z_mm, 1});
  const std::vector<std::vector<const double*>> reflection_blocks(reflections.size(), {k, cam, scr});

  RefinementSummary summary;
  // Start weights: about what each finder achieves (px); then each term's own RMS.
  double sigma[3] = {0.1, 0.1, 0.2};
  for (int round = 0; round < 2; ++round) {
    ceres::Problem problem;
    for (size_t i = 0; i < corners.size(); ++i) {
      CornerCost c = corners[i];
      c.weight = 1 / sigma[0];
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CornerCost, 2, 9, 6>(new CornerCost(c)), new ceres::HuberLoss(2.5), k,
                               const_cast<double*>(corner_blocks[i][1]));
    }
    for (const auto& e : edges) {
      EdgeCost c = e;
      c.weight = 1 / sigma[1];
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EdgeCost, 1, 9, 6, 1>(new EdgeCost(c)), new ceres::HuberLoss(2.5), k, cam,
                               &offset);
    }
    for (const auto& f : reflections) {
      ReflectionCost c = f;
      c.weight = 1 / sigma[2];
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReflectionCost, 2, 9, 6, 6>(new ReflectionCost(c)), new ceres::HuberLoss(2.5),
                               k, cam, scr);
    }
    problem.SetManifold(k, new ceres::SubsetManifold(9, {8}));  // k3 stays where the intrinsics started it
    if (edges.empty()) problem.SetParameterBlockConstant(&offset);
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = 200;
    options.function_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    options.gradient_tolerance = 1e-16;
    ceres::Solver::Summary s;
    ceres::Solve(options, &problem, &s);
    summary.iterations += static_cast<int>(s.iterations.size());
    summary.converged = s.termination_type == ceres::CONVERGENCE;
    summary.charuco_rms_px = Rms<CornerCost, 2>(corners, corner_blocks);
    summary.edge_rms_px = Rms<EdgeCost, 1>(edges, edge_blocks);
    summary.reflection_rms_px = Rms<ReflectionCost, 2>(reflections, reflection_blocks);
    sigma[0] = std::max(summary.charuco_rms_px, 0.005);
    sigma[1] = std::max(summary.edge_rms_px, 0.005);
    sigma[2] = std::max(summary.reflection_rms_px, 0.005);
  }
  summary.edge_offset_px = offset;
  camera->fx = k[0], camera->fy = k[1], camera->cx = k[2], camera->cy = k[3];
  camera->k1 = k[4], camera->k2 = k[5], camera->p1 = k[6], camera->p2 = k[7], camera->k3 = k[8];
  camera->world_from_camera = FromBlock(cam).inverse();
  screen->world_from_screen = FromBlock(scr);
  for (size_t v = 0; v < obs->views.size(); ++v) obs->views[v].camera_from_board = FromBlock(boards[v].data());
  return summary;
}

}  // namespace anamorph::deflect
