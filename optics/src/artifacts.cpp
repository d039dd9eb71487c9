#include "anamorph/optics/artifacts.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/verification.h"

namespace anamorph::optics {
namespace {

// One square root: sqrt is monotonic and correctly rounded, so this is
// exactly the largest of the three edge lengths.
double LongestEdge(const mesh::Vertices& V, const Eigen::RowVector3i& f) {
  const Eigen::RowVector3d a = V.row(f(0)), b = V.row(f(1)), c = V.row(f(2));
  return std::sqrt(std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
}

// The intended path of each optic: the most common signature among the
// vertices that first meet it. Two glass spheres side by side each have
// their own; only a path other than its optic's own (a second bounce, TIR)
// is a different propagation path.
std::unordered_map<int, std::uint64_t> DominantSignatures(const VertexPaths& paths) {
  std::unordered_map<int, std::unordered_map<std::uint64_t, int>> count;
  // Neighbouring vertices mostly share their path: one lookup per run of them.
  int* run = nullptr;
  int run_entry = 0;
  std::uint64_t run_signature = 0;
  for (size_t v = 0; v < paths.status.size(); ++v) {
    if (paths.status[v] != VertexStatus::kMapped) continue;
    if (run == nullptr || paths.entry[v] != run_entry || paths.signature[v] != run_signature) {
      run_entry = paths.entry[v];
      run_signature = paths.signature[v];
      run = &count[run_entry][run_signature];  // references into an unordered_map stay valid
    }
    ++*run;
  }
  std::unordered_map<int, std::uint64_t> dominant;
  for (const auto& [entry, signatures] : count) {
    std::uint64_t best = 0;
    int best_count = -1;
    for (const auto& [signature, n] : signatures) {
      if (n > best_count || (n == best_count && signature < best)) best = signature, best_count = n;
    }
    dominant[entry] = best;
  }
  return dominant;
}

// Faces whose growth from target to deformed exceeds max_stretch x the median growth.
std::vector<std::uint8_t> StretchedFaces(const mesh::TriMesh& target, const mesh::TriMesh& deformed, double max_stretch,
                                         int& count) {
  const int n = deformed.NumFaces();
  std::vector<double> growth(n);
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 4096), [&](const tbb::blocked_range<int>& range) {
    for (int f = range.begin(); f != range.end(); ++f) {
      const double before = LongestEdge(target.V, deformed.F.row(f));
      growth[f] = before > 0 ? LongestEdge(deformed.V, deformed.F.row(f)) / before : 0;
    }
  });
  std::vector<double> sorted = growth;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double limit = max_stretch * (n > 0 ? sorted[n / 2] : 0);
  std::vector<std::uint8_t> stretched(n, 0);
  count = 0;
  for (int f = 0; f < n; ++f) count += stretched[f] = growth[f] > limit;
  return stretched;
}

}  // namespace

void ArtifactOptions::Check() const {
  auto non_negative = [](const char* name, double x) {
    if (!(x >= 0) || !std::isfinite(x)) throw Error(std::string("artifacts.") + name + " = " + Str(x) + ": must be >= 0");
  };
  non_negative("w_reflection", w_reflection);
  non_negative("w_occlusion", w_occlusion);
  non_negative("w_path", w_path);
  non_negative("w_disparity", w_disparity);
  if (!(tolerance_px > 0)) throw Error("artifacts.tolerance_px = " + Str(tolerance_px) + ": must be > 0");
  if (!(max_stretch > 1)) throw Error("artifacts.max_stretch = " + Str(max_stretch) + ": must be > 1");
}

ArtifactReport FindArtifacts(const mesh::TriMesh& target, const DeformResult& deformed, const VertexPaths& paths,
                             const ViewBuffer& intended, const ViewBuffer& physical, const Camera& camera,
                             const ArtifactOptions& options) {
  options.Check();
  ArtifactReport report;
  report.width = camera.width();
  report.height = camera.height();
  report.pixel_class.assign(static_cast<size_t>(report.width) * report.height, kNoArtifact);
  const std::unordered_map<int, std::uint64_t> dominant = DominantSignatures(paths);
  int first_optic = -1;
  for (const auto& [entry, signature] : dominant) {
    if (entry >= 0 && (first_optic < 0 || entry < first_optic)) first_optic = entry, report.dominant_signature = signature;
  }
  auto is_dominant = [&](int entry, std::uint64_t signature) {
    const auto it = dominant.find(entry);
    return it != dominant.end() && it->second == signature;
  };
  const std::vector<std::uint8_t> stretched =
      StretchedFaces(target, deformed.mesh, options.max_stretch, report.stretched_faces);
  // Whether a view sees the sculpture within the tolerance of a pixel: a
  // silhouette that differs by less than that is not an artifact.
  const int reach = std::max(0, static_cast<int>(options.tolerance_px));
  auto sees_near = [&](const ViewBuffer& view, int x, int y) {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < report.width && yy < report.height && view.face[view.Index(xx, yy)] >= 0) return true;
      }
    }
    return false;
  };
  // Rows in parallel: each pixel writes its own class, each row its own
  // counts, summed in row order afterwards (integers: the same sums).
  std::vector<std::array<int, 4>> row_counts(report.height, std::array<int, 4>{});  // R, O, P, D
  tbb::parallel_for(tbb::blocked_range<int>(0, report.height, 8), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      std::array<int, 4>& counts = row_counts[y];
      for (int x = 0; x < report.width; ++x) {
        const int i = intended.Index(x, y);
        const bool a = intended.face[i] >= 0, b = physical.face[i] >= 0;
        if (!a && !b) continue;
        if (a != b && sees_near(a ? physical : intended, x, y)) continue;  // silhouette within tolerance
        ArtifactClass c = kNoArtifact;
        if (!b) {
          c = kOcclusion;  // the intended point is not shown at all
        } else {
          const int face = physical.face[i];
          const auto projected = camera.Project(PointOnFace(target.V, deformed.mesh.F.row(face), physical.u[i], physical.v[i]));
          const bool in_place = projected && (*projected - Eigen::Vector2d(x + 0.5, y + 0.5)).norm() <= options.tolerance_px;
          if (physical.via_optics[i]) {
            if (!is_dominant(physical.entry[i], physical.signature[i]) || physical.tir[i] || stretched[face]) c = kPath;
            else if (!a) c = kReflection;     // sculpture where none is intended, or seen twice
            else if (!in_place) c = kOcclusion;  // another part of the deformed sculpture is in front
          } else if (!(a && in_place)) {
            // The deformed sculpture itself, seen directly: before the intended point, or where none is meant.
            c = a ? kOcclusion : kReflection;
          }
        }
        if (c == kNoArtifact && b && !deformed.unrealisable_vertex.empty()) {
          const Eigen::RowVector3i corners = deformed.mesh.F.row(physical.face[i]);
          if (deformed.unrealisable_vertex[corners(0)] || deformed.unrealisable_vertex[corners(1)] ||
              deformed.unrealisable_vertex[corners(2)]) {
            c = kDisparity;
          }
        }
        report.pixel_class[i] = c;
        counts[0] += c == kReflection;
        counts[1] += c == kOcclusion;
        counts[2] += c == kPath;
        counts[3] += c == kDisparity;
      }
    }
  });
  for (const std::array<int, 4>& counts : row_counts) {
    report.R += counts[0];
    report.O += counts[1];
    report.P += counts[2];
    report.D += counts[3];
  }
  report.E = options.w_reflection * report.R + options.w_occlusion * report.O + options.w_path * report.P +
             options.w_disparity * report.D;
  return report;
}

}  // namespace anamorph::optics
