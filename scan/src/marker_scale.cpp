// Marker corners triangulated with the COLMAP cameras, and the scale with its
// standard error over the markers.
#include "anamorph/scan/marker_scale.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/marker_corners.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

struct Observation {
  const Eigen::Isometry3d* camera_from_world;
  Eigen::Vector2d point;  // normalised image coordinates
  double focal_px;        // to express residuals in pixels
};

struct Sighting {
  const ColmapImage* image;
  const ColmapCamera* camera;
  const MarkerSighting* marker;
};

constexpr double kMinSquareness = 0.75;

Eigen::Vector2d Residual(const Observation& o, const Eigen::Vector3d& X) {
  const Eigen::Vector3d x = *o.camera_from_world * X;
  return x.head<2>() / x.z() - o.point;
}

// Linear (DLT) start, then Gauss-Newton on the reprojection error.
bool Triangulate(const std::vector<Observation>& obs, Eigen::Vector3d* X) {
  Eigen::MatrixXd A(2 * obs.size(), 4);
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const Eigen::Matrix<double, 3, 4> P = obs[k].camera_from_world->matrix().topRows(3);
    A.row(2 * k) = obs[k].point.x() * P.row(2) - P.row(0);
    A.row(2 * k + 1) = obs[k].point.y() * P.row(2) - P.row(1);
  }
  const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
  if (!(std::abs(h[3]) > 1e-12)) return false;
  *X = h.head<3>() / h[3];
  for (int it = 0; it < 8; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const Observation& o : obs) {
      const Eigen::Vector3d x = *o.camera_from_world * *X;
      if (!(x.z() > 0)) return false;  // behind a camera
      Eigen::Matrix<double, 2, 3> J;
      J << 1 / x.z(), 0, -x.x() / (x.z() * x.z()), 0, 1 / x.z(), -x.y() / (x.z() * x.z());
      J = J * o.camera_from_world->linear();
      const Eigen::Vector2d r = x.head<2>() / x.z() - o.point;
      JtJ += J.transpose() * J;
      Jtr += J.transpose() * r;
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) return false;
    *X += step;
    if (step.norm() < 1e-12 * (1 + X->norm())) break;
  }
  return X->allFinite();
}

// Triangulates one corner; drops observations more than 2 px off and retries.
bool Corner(std::vector<Observation> obs, Eigen::Vector3d* X, double* rms_px, int* n) {
  for (int pass = 0; pass < 2; ++pass) {
    if (obs.size() < 2 || !Triangulate(obs, X)) return false;
    std::vector<Observation> kept;
    double sse = 0;
    for (const Observation& o : obs) {
      const double r = Residual(o, *X).norm() * o.focal_px;
      if (r <= 2) kept.push_back(o), sse += r * r;
    }
    *rms_px = kept.empty() ? 1e9 : std::sqrt(sse / kept.size());
    *n = static_cast<int>(kept.size());
    if (kept.size() == obs.size()) return true;
    obs = std::move(kept);
  }
  return obs.size() >= 2 && Triangulate(obs, X);
}

}  // namespace

MarkerScale ScaleFromMarkers(const ColmapModel& m, const fs::path& images, const PhotoOptions& o) {
  std::vector<MarkerImage> found;
  for (const auto& im : m.images) found.push_back(FindMarkers(ReadGreyImage(images / im.name), o.dictionary));
  return ScaleFromSightings(m, found, o, "'" + images.string() + "'");
}

MarkerScale ScaleFromSightings(const ColmapModel& m, const std::vector<MarkerImage>& found, const PhotoOptions& o,
                               const std::string& where) {
  std::map<int, const ColmapCamera*> cams;
  for (const auto& c : m.cameras) cams[c.id] = &c;
  // obs[marker][corner]
  std::map<int, std::array<std::vector<Observation>, 4>> obs;
  std::map<int, int> views;
  std::map<int, std::vector<Sighting>> sightings;
  double side_fraction = 1;
  for (std::size_t i = 0; i < m.images.size() && i < found.size(); ++i) {
    const ColmapImage& im = m.images[i];
    const ColmapCamera& cam = *cams.at(im.camera_id);
    side_fraction = found[i].side_fraction;
    for (const MarkerSighting& s : found[i].markers) {
      ++views[s.id];
      sightings[s.id].push_back({&im, &cam, &s});
    }
  }
  // Sightings at a grazing angle are biased (cells a few pixels deep: docs/scan.md);
  // a marker seen near square-on in two or more images is measured there only.
  for (const auto& [id, list] : sightings) {
    int square_on = 0;
    for (const Sighting& s : list) square_on += Squareness(*s.marker) >= kMinSquareness;
    for (const Sighting& s : list) {
      if (square_on >= 2 && Squareness(*s.marker) < kMinSquareness) continue;
      for (int c = 0; c < 4; ++c)
        obs[id][c].push_back({&s.image->camera_from_world, NormalisedPoint(*s.camera, s.marker->corners[c]), s.camera->params[0]});
    }
  }
  MarkerScale out;
  std::vector<double> sides_of_marker;
  for (const auto& [id, corner_obs] : obs) {
    std::array<Eigen::Vector3d, 4> X;
    PhotoMarker pm;
    pm.id = id;
    pm.views = views[id];
    double sse = 0;
    bool ok = true;
    for (int c = 0; c < 4 && ok; ++c) {
      double rms = 0;
      int n = 0;
      ok = Corner(corner_obs[c], &X[c], &rms, &n);
      sse += rms * rms;
    }
    if (!ok) continue;
    pm.reprojection_px = std::sqrt(sse / 4);
    double side = 0;  // of the marker, from its midline square
    for (int c = 0; c < 4; ++c) side += (X[c] - X[(c + 1) % 4]).norm() / (4 * side_fraction);
    pm.side_mm = side;  // model units until the scale is known
    pm.centre_mm = (X[0] + X[1] + X[2] + X[3]) / 4;  // model units until then
    out.markers.push_back(pm);
  }
  // Robust: markers whose scale is far from the median are outliers.
  std::vector<double> scales;
  for (const PhotoMarker& pm : out.markers) scales.push_back(o.marker_size_mm / pm.side_mm);
  if (!scales.empty()) {
    const double median = MidpointMedian(scales);  // the markers are few: no upper-middle bias
    std::vector<double> dev;
    for (double s : scales) dev.push_back(std::abs(s - median));
    const double limit = std::max(3.5 * 1.4826 * MidpointMedian(dev), 0.002 * median);
    std::vector<double> used;
    for (std::size_t k = 0; k < scales.size(); ++k)
      if (std::abs(scales[k] - median) <= limit) out.markers[k].used = true, used.push_back(scales[k]);
    double mean = 0, var = 0;
    for (double s : used) mean += s / used.size();
    for (double s : used) var += (s - mean) * (s - mean);
    const double sd = used.size() > 1 ? std::sqrt(var / (used.size() - 1)) : 0;
    out.used = static_cast<int>(used.size());
    out.mm_per_unit = mean;
    out.side_spread = sd / mean;
    out.mm_per_unit_error = used.size() > 1 ? sd / std::sqrt(static_cast<double>(used.size())) : mean;
    for (PhotoMarker& pm : out.markers) {
      pm.side_mm *= mean;
      pm.centre_mm *= mean;
      pm.side_residual = pm.side_mm / o.marker_size_mm - 1;
    }
  }
  if (out.used < o.min_markers) {
    throw Error("photos: " + std::to_string(out.used) + " ArUco marker(s) of dictionary " + o.dictionary +
                " could be measured in two or more registered images of " + where + " (" +
                std::to_string(out.markers.size()) + " triangulated, " + std::to_string(obs.size()) +
                " seen); the scale needs at least " + std::to_string(o.min_markers) +
                ": put 4 or more markers with a white margin on the clamp ring so that every photo sees several, "
                "or give --marker-size 0 and --die-diameter to scale from the die");
  }
  const double relative = out.mm_per_unit_error / out.mm_per_unit;
  if (!(relative <= o.max_scale_error))
    throw Error("photos: the scale from " + std::to_string(out.used) + " ArUco markers is uncertain to " +
                Str(std::round(relative * 1e4) / 100) + " % (standard error; the markers' sides spread " +
                Str(std::round(out.side_spread * 1e4) / 100) + " %), above photos.max_scale_error " +
                Str(100 * o.max_scale_error) + " %: put more markers on the ring (8 or more), take the photos closer or print "
                "larger markers (40 px or more across in the photos), or accept it with --max-scale-error");
  return out;
}

}  // namespace anamorph::scan
