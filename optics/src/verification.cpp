#include "anamorph/optics/verification.h"

#include <algorithm>
#include <cmath>

namespace anamorph::optics {

Eigen::Vector3d PointOnFace(const mesh::Vertices& V, const Eigen::RowVector3i& face, double u, double v) {
  return ((1 - u - v) * V.row(face(0)) + u * V.row(face(1)) + v * V.row(face(2))).transpose();
}

VerificationStats Verify(const mesh::TriMesh& target, const mesh::Faces& deformed_faces, const ViewBuffer& intended,
                         const ViewBuffer& physical, const Camera& camera) {
  VerificationStats s;
  s.width = camera.width();
  s.height = camera.height();
  s.error_px.assign(static_cast<size_t>(s.width) * s.height, std::nanf(""));
  std::vector<float> errors;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const int i = intended.Index(x, y);
      const bool a = intended.face[i] >= 0, b = physical.face[i] >= 0;
      s.intended_pixels += a;
      s.physical_pixels += b;
      s.union_pixels += a || b;
      if (!(a && b)) continue;
      ++s.both_pixels;
      // The deformed face's corners are the target's vertices, maybe reordered.
      const Eigen::Vector3d p = PointOnFace(target.V, deformed_faces.row(physical.face[i]), physical.u[i], physical.v[i]);
      const auto projected = camera.Project(p);
      const float error = projected ? static_cast<float>((*projected - Eigen::Vector2d(x + 0.5, y + 0.5)).norm())
                                    : std::numeric_limits<float>::infinity();
      s.error_px[i] = error;
      errors.push_back(error);
      s.agreeing_pixels += error <= 1.0f;
    }
  }
  s.agreement = s.union_pixels > 0 ? double(s.agreeing_pixels) / s.union_pixels : 0.0;
  if (!errors.empty()) {
    auto quantile = [&](double q) {
      const size_t k = std::min(errors.size() - 1, static_cast<size_t>(q * (errors.size() - 1) + 0.5));
      std::nth_element(errors.begin(), errors.begin() + k, errors.end());
      return double(errors[k]);
    };
    s.error_px_median = quantile(0.5);
    s.error_px_p95 = quantile(0.95);
    s.error_px_max = *std::max_element(errors.begin(), errors.end());
  }
  return s;
}

}  // namespace anamorph::optics
